//! The MUP-QBAF structure rules (paper Def. of a MUP-QBAF for O; SPEC §3): (i) no relation leaves an
//! option, (ii) every non-option argument has a path to an option, (iii) no cycles.

use crate::qbaf::{Qbaf, RelationKind, Topology};

/// A violated structure rule, naming the offending arguments or relation.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum StructureError {
    #[error(
        "option {option:?} has an outgoing {kind} to {to:?}: relations may not leave an option"
    )]
    OptionHasOutgoing {
        option: String,
        kind: RelationKind,
        to: String,
    },
    #[error("argument {argument:?} has no path to any option")]
    NoPathToOption { argument: String },
    #[error("the relations form a cycle: {}", members.join(" -> "))]
    Cycle { members: Vec<String> },
    #[error("option {option:?} is not a declared argument")]
    UnknownOption { option: String },
    #[error("option {option:?} is listed more than once")]
    DuplicateOption { option: String },
    #[error("a MUP-QBAF needs at least one option")]
    NoOptions,
}

/// Checks the three rules; `is_option[i]` marks option arguments. Returns the topology (acyclic).
pub fn check(qbaf: &Qbaf, is_option: &[bool]) -> Result<Topology, StructureError> {
    for r in qbaf.relations() {
        if is_option[r.from] {
            return Err(StructureError::OptionHasOutgoing {
                option: qbaf.id(r.from).to_string(),
                kind: r.kind,
                to: qbaf.id(r.to).to_string(),
            });
        }
    }
    let topology = Topology::new(qbaf);
    if let Some(cycle) = topology.cycle() {
        return Err(StructureError::Cycle {
            members: cycle.iter().map(|&i| qbaf.id(i).to_string()).collect(),
        });
    }
    let options: Vec<usize> = (0..qbaf.len()).filter(|&i| is_option[i]).collect();
    let reaches = topology.reaching(&options, |_| true);
    if let Some(i) = (0..qbaf.len()).find(|&i| !reaches[i]) {
        return Err(StructureError::NoPathToOption {
            argument: qbaf.id(i).to_string(),
        });
    }
    Ok(topology)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(rel: &[(&str, &str, bool)]) -> (Qbaf, Vec<bool>) {
        let mut b = Qbaf::builder();
        for id in ["o1", "o2", "a", "b", "c"] {
            b = b.argument(id, 0.5).unwrap();
        }
        for &(f, t, attack) in rel {
            b = if attack {
                b.attack(f, t)
            } else {
                b.support(f, t)
            }
            .unwrap();
        }
        (b.build(), vec![true, true, false, false, false])
    }

    #[test]
    fn rules() {
        let (g, o) = q(&[("a", "o1", true), ("b", "a", false), ("c", "o2", false)]);
        assert!(check(&g, &o).is_ok());

        let (g, o) = q(&[
            ("a", "o1", true),
            ("o1", "b", true),
            ("b", "o2", true),
            ("c", "o2", true),
        ]);
        assert_eq!(
            check(&g, &o).err(),
            Some(StructureError::OptionHasOutgoing {
                option: "o1".into(),
                kind: RelationKind::Attack,
                to: "b".into()
            })
        );

        let (g, o) = q(&[("a", "o1", true), ("b", "o1", true)]);
        assert_eq!(
            check(&g, &o).err(),
            Some(StructureError::NoPathToOption {
                argument: "c".into()
            })
        );

        let (g, o) = q(&[
            ("a", "b", true),
            ("b", "c", true),
            ("c", "a", true),
            ("a", "o1", true),
        ]);
        match check(&g, &o) {
            Err(StructureError::Cycle { mut members }) => {
                members.sort();
                assert_eq!(members, vec!["a", "b", "c"]);
            }
            other => panic!("{other:?}"),
        }
    }
}
