//! A MUP-QBAF ⟨A, τ, R⁺, R⁻, O, U, p̂⟩ compiled for repeated evaluation: the structure is checked once,
//! then sessions evaluate activation patterns, base scores and preferences against it.

use super::activation::{self, Activation};
use super::preferences::{Profile, Sign};
use super::select::{Decision, Selection, TiePolicy, Warning, mupcr};
use super::structure::{self, StructureError};
use crate::qbaf::{
    BaseScore, Qbaf, QbafError, RelationKind, SemanticsKind, SolverOptions, Topology,
};
use crate::with_semantics;

/// What the decision layer needs to know about an argument besides its id and base score.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ArgumentInfo {
    pub label: Option<String>,
    /// A user id, `task` or `option`.
    pub owner: Option<String>,
    pub activation: Activation,
}

/// A structurally valid MUP-QBAF: its QBAF, which arguments are options (in option order), argument
/// metadata and the declared users.
#[derive(Clone, Debug)]
pub struct MupFramework {
    qbaf: Qbaf,
    topology: Topology,
    options: Vec<usize>,
    is_option: Vec<bool>,
    info: Vec<ArgumentInfo>,
    users: Vec<String>,
    /// The distinct owners of the arguments, and each argument's index into them: the consistency
    /// check then matches each owner against the profile's users once, not once per argument.
    owners: Vec<String>,
    owner_of: Vec<Option<u32>>,
}

/// The mutable part of a session: what is active, the base scores, p̂ and how to decide.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    /// Explicitly activated arguments, by argument index (options are always active).
    pub explicit: Vec<bool>,
    /// τ by argument index.
    pub base: Vec<f64>,
    pub profile: Profile,
    pub semantics: SemanticsKind,
    pub tie_policy: TiePolicy,
}

/// The result of evaluating a [`State`].
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// Effective activation by argument index (explicit, derived and options).
    pub active: Vec<bool>,
    /// σ by argument index; 0 for inactive arguments.
    pub strengths: Vec<f64>,
    pub selection: Selection,
    pub decision: Decision,
}

impl MupFramework {
    /// Checks the structure rules. `options` are argument indices in option order.
    pub fn new(
        qbaf: Qbaf,
        options: Vec<usize>,
        info: Vec<ArgumentInfo>,
        users: Vec<String>,
    ) -> Result<Self, StructureError> {
        if options.is_empty() {
            return Err(StructureError::NoOptions);
        }
        let mut is_option = vec![false; qbaf.len()];
        for &o in &options {
            if is_option[o] {
                return Err(StructureError::DuplicateOption {
                    option: qbaf.id(o).to_string(),
                });
            }
            is_option[o] = true;
        }
        let topology = structure::check(&qbaf, &is_option)?;
        let mut info = info;
        info.resize(qbaf.len(), ArgumentInfo::default());
        let mut owners: Vec<String> = Vec::new();
        let owner_of = info
            .iter()
            .map(|i| {
                let o = i.owner.as_deref()?;
                let k = owners.iter().position(|x| x == o).unwrap_or_else(|| {
                    owners.push(o.to_string());
                    owners.len() - 1
                });
                Some(k as u32)
            })
            .collect();
        Ok(Self {
            qbaf,
            topology,
            options,
            is_option,
            info,
            users,
            owners,
            owner_of,
        })
    }

    pub fn qbaf(&self) -> &Qbaf {
        &self.qbaf
    }

    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Option argument indices in option order.
    pub fn options(&self) -> &[usize] {
        &self.options
    }

    pub fn option_ids(&self) -> Vec<&str> {
        self.options
            .iter()
            .map(|&o| self.qbaf.id(o).as_str())
            .collect()
    }

    pub fn is_option(&self, i: usize) -> bool {
        self.is_option[i]
    }

    pub fn info(&self, i: usize) -> &ArgumentInfo {
        &self.info[i]
    }

    pub fn users(&self) -> &[String] {
        &self.users
    }

    /// Adds arguments and relations (dynamic changes, Sec. 4.2.4), re-checking the structure rules.
    /// The receiver is unchanged on error.
    pub fn extend(
        &self,
        arguments: Vec<(crate::qbaf::ArgumentId, BaseScore, ArgumentInfo)>,
        relations: Vec<(RelationKind, String, String)>,
    ) -> Result<Self, ExtendError> {
        let mut qbaf = self.qbaf.clone();
        let mut info = self.info.clone();
        for (i, (id, score, meta)) in arguments.into_iter().enumerate() {
            qbaf.push_argument(id, score)
                .map_err(|e| ExtendError::Argument(i, e))?;
            info.push(meta);
        }
        for (i, (kind, from, to)) in relations.iter().enumerate() {
            qbaf.push_relation(*kind, from, to, i)
                .map_err(|e| ExtendError::Relation(i, e))?;
        }
        MupFramework::new(qbaf, self.options.clone(), info, self.users.clone())
            .map_err(ExtendError::Structure)
    }

    /// Whether argument `i` is derived (`any_supporter`): it follows its supporters, so it is never a
    /// free variable of the combination analysis.
    pub fn is_derived(&self, i: usize) -> bool {
        self.info[i].activation == Activation::AnySupporter
    }

    /// σ by argument index for an effective activation (inactive arguments get 0).
    pub fn strengths(&self, kind: SemanticsKind, base: &[f64], active: &[bool]) -> Vec<f64> {
        self.topology
            .solve(kind, base, Some(active), &SolverOptions::default())
            .strengths
    }

    /// Evaluates a session state: activation, strengths, MUPCR and consistency warnings.
    pub fn evaluate(&self, state: &State) -> Evaluation {
        // The same pass as `strengths`, without converting the activation back and forth.
        let t = &self.topology;
        let active_pos = activation::closure_positions(self, &state.explicit, &[]);
        let active = t.to_arguments(&active_pos);
        let base_pos = t.to_positions(&state.base);
        let mut sigma = vec![0.0; t.len()];
        with_semantics!(state.semantics, S => t.pass::<S>(&base_pos, Some(&active_pos), &mut sigma));
        let strengths = t.to_arguments(&sigma);
        let option_strengths: Vec<f64> = self.options.iter().map(|&o| strengths[o]).collect();
        let ids = self.option_ids();
        let selection = mupcr(&option_strengths, &state.profile, &state.tie_policy, &ids);
        let warnings = self.consistency_warnings(&active, &state.profile);
        let decision = Decision::new(
            &selection,
            &ids,
            &option_strengths,
            &state.tie_policy,
            warnings,
        );
        Evaluation {
            active,
            strengths,
            selection,
            decision,
        }
    }

    /// pro(o) and con(o) (paper Def. of pro/con arguments) over the active graph: for option k,
    /// `(pro[k][a], con[k][a])` says whether argument a has an even / odd-parity path to it.
    pub fn pro_con(&self, active: &[bool]) -> Vec<(Vec<bool>, Vec<bool>)> {
        let t = &self.topology;
        self.options
            .iter()
            .map(|&o| {
                let n = t.len();
                // reached[parity][position]; parity 1 = odd number of attacks.
                let mut reached = [vec![false; n], vec![false; n]];
                let start = t.position(o);
                let mut stack = vec![(start, 0usize)];
                while let Some((p, parity)) = stack.pop() {
                    let edges = t
                        .attackers(p)
                        .iter()
                        .map(|&q| (q, 1))
                        .chain(t.supporters(p).iter().map(|&q| (q, 0)));
                    for (q, flip) in edges {
                        let q = q as usize;
                        let np = parity ^ flip;
                        if active[t.order()[q] as usize] && !reached[np][q] {
                            reached[np][q] = true;
                            stack.push((q, np));
                        }
                    }
                }
                let [even, odd] = reached;
                (t.to_arguments(&even), t.to_arguments(&odd))
            })
            .collect()
    }

    /// Consistent-user check (paper Def. "consistent user"; SPEC §5). Users owning no active argument
    /// are not checked.
    pub fn consistency_warnings(&self, active: &[bool], profile: &Profile) -> Vec<Warning> {
        let users = profile.users();
        // The profile user of each distinct owner, then of each active argument.
        let user_of_owner: Vec<Option<usize>> = self
            .owners
            .iter()
            .map(|o| users.iter().position(|u| u == o))
            .collect();
        let user_of = |a: usize| -> Option<usize> {
            if active[a] {
                user_of_owner[self.owner_of[a]? as usize]
            } else {
                None
            }
        };
        let mut owns = vec![false; users.len()];
        for a in 0..self.qbaf.len() {
            if let Some(u) = user_of(a) {
                owns[u] = true;
            }
        }
        if !owns.contains(&true) {
            return Vec::new();
        }
        // seen[u][k]: parity bits (EVEN | ODD) of the paths from u's active arguments to option k.
        let m = self.options.len();
        let mut seen = vec![0u8; users.len() * m];
        let mut parity = vec![0u8; self.topology.len()];
        for k in 0..m {
            self.path_parities(k, active, &mut parity);
            for a in 0..self.qbaf.len() {
                if let Some(u) = user_of(a) {
                    seen[u * m + k] |= parity[self.topology.position(a)];
                }
            }
        }
        let mut warnings = Vec::new();
        for (u, user) in users.iter().enumerate() {
            if !owns[u] {
                continue;
            }
            for (k, &o) in self.options.iter().enumerate() {
                let has_pro = seen[u * m + k] & EVEN != 0;
                let has_con = seen[u * m + k] & ODD != 0;
                let option = self.qbaf.id(o).as_str();
                let sign = profile.sign(u, k);
                let problem = match sign {
                    Sign::Plus if !has_pro => Some(format!(
                        "{user} prefers {option} but none of their active arguments is pro {option}"
                    )),
                    Sign::Minus if !has_con => Some(format!(
                        "{user} rejects {option} but none of their active arguments is con {option}"
                    )),
                    Sign::Zero if has_pro != has_con => Some(format!(
                        "{user} is indifferent to {option} but their active arguments are only {} it",
                        if has_pro { "pro" } else { "con" }
                    )),
                    _ => None,
                };
                if let Some(message) = problem {
                    warnings.push(Warning {
                        kind: "inconsistent_user".into(),
                        user: Some(user.clone()),
                        option: Some(option.to_string()),
                        preference: Some(sign),
                        message,
                    });
                }
            }
        }
        warnings
    }

    /// Path parities to option `k` over the active arguments, by position: bit [`EVEN`] when some path
    /// has an even number of attacks (pro), [`ODD`] when some path has an odd number (con). One sweep
    /// in reverse topological order pushes each argument's parities to its parents; same sets as
    /// [`MupFramework::pro_con`].
    fn path_parities(&self, k: usize, active: &[bool], parity: &mut [u8]) {
        let t = &self.topology;
        parity.fill(0);
        let start = t.position(self.options[k]);
        parity[start] = EVEN; // the empty path, removed below
        for p in (0..=start).rev() {
            let here = parity[p];
            if here == 0 {
                continue;
            }
            let flipped = ((here & EVEN) << 1) | ((here & ODD) >> 1);
            for &q in t.attackers(p) {
                if active[t.order()[q as usize] as usize] {
                    parity[q as usize] |= flipped;
                }
            }
            for &q in t.supporters(p) {
                if active[t.order()[q as usize] as usize] {
                    parity[q as usize] |= here;
                }
            }
        }
        // Paths have length > 0 and the graph is acyclic: the option is neither pro nor con itself.
        parity[start] = 0;
    }
}

const EVEN: u8 = 1;
const ODD: u8 = 2;

/// Why extending a framework failed; the index is the position in the added list.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExtendError {
    #[error("add_arguments[{0}]: {1}")]
    Argument(usize, QbafError),
    #[error("add_relations[{0}]: {1}")]
    Relation(usize, QbafError),
    #[error(transparent)]
    Structure(StructureError),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mup::{Case, DecisionStatus};

    /// Paper Example 1 (Sec. 5.3): CG4, CG5 and CR3, then T3 and T1.
    fn example1() -> MupFramework {
        let q = Qbaf::builder()
            .argument("r", 0.5)
            .unwrap()
            .argument("not_r", 0.5)
            .unwrap()
            .argument("T1", 0.5)
            .unwrap()
            .argument("T3", 0.5)
            .unwrap()
            .argument("CG4", 0.5)
            .unwrap()
            .argument("CG5", 0.5)
            .unwrap()
            .argument("CR3", 0.5)
            .unwrap()
            .attack("T1", "r")
            .unwrap()
            .support("T1", "not_r")
            .unwrap()
            .support("T3", "T1")
            .unwrap()
            .attack("CG4", "not_r")
            .unwrap()
            .support("CG4", "r")
            .unwrap()
            .attack("CG5", "not_r")
            .unwrap()
            .support("CG5", "r")
            .unwrap()
            .attack("CR3", "r")
            .unwrap()
            .support("CR3", "not_r")
            .unwrap()
            .build();
        let owner = |o: &str| ArgumentInfo {
            owner: Some(o.into()),
            ..Default::default()
        };
        let info = vec![
            owner("option"),
            owner("option"),
            ArgumentInfo {
                activation: Activation::AnySupporter,
                ..owner("task")
            },
            owner("task"),
            owner("caregiver"),
            owner("caregiver"),
            owner("care_recipient"),
        ];
        MupFramework::new(
            q,
            vec![0, 1],
            info,
            vec!["caregiver".into(), "care_recipient".into()],
        )
        .unwrap()
    }

    fn state(f: &MupFramework, active: &[&str]) -> State {
        let mut explicit = vec![false; f.qbaf().len()];
        for a in active {
            explicit[f.qbaf().index_of(a).unwrap()] = true;
        }
        let mut profile = Profile::new(f.users().to_vec(), 2);
        profile.set(0, 0, Sign::Plus); // caregiver wants r, not not_r
        profile.set(0, 1, Sign::Minus);
        profile.set(1, 0, Sign::Minus); // care recipient does not
        profile.set(1, 1, Sign::Plus);
        State {
            explicit,
            base: f.qbaf().base_scores().to_vec(),
            profile,
            semantics: SemanticsKind::QuadraticEnergy,
            tie_policy: TiePolicy::Report,
        }
    }

    #[test]
    fn paper_example_1() {
        let f = example1();
        let e = f.evaluate(&state(&f, &["CG4", "CG5", "CR3"]));
        assert_eq!(e.decision.case, Case::C1);
        assert_eq!(e.decision.selected.as_deref(), Some("r"));
        // E(r) = 0.5 + 0.5 − 0.5 = 0.5 → σ(r) = 0.6; σ(¬r) = 0.4 (paper: 0.6 / 0.4).
        assert!((e.decision.strengths["r"] - 0.6).abs() < 1e-12);
        assert!((e.decision.strengths["not_r"] - 0.4).abs() < 1e-12);
        assert!(e.decision.warnings.is_empty(), "{:?}", e.decision.warnings);

        // T3 activates, T1 follows (any_supporter).
        let e = f.evaluate(&state(&f, &["CG4", "CG5", "CR3", "T3"]));
        assert!(e.active[f.qbaf().index_of("T1").unwrap()]);
        assert_eq!(e.decision.selected.as_deref(), Some("not_r"));
        // σ(T1) = 0.6, E(r) = 1 − 0.5 − 0.6 = −0.1 → σ(r) = 0.5 − 0.5·0.01/1.01 ≈ 0.495.
        let r = 0.5 - 0.5 * 0.01 / 1.01;
        assert!((e.decision.strengths["r"] - r).abs() < 1e-12);
        assert!((e.decision.strengths["not_r"] - (1.0 - r)).abs() < 1e-12);
        assert_eq!(e.decision.status, DecisionStatus::Resolved);
    }

    #[test]
    fn inconsistent_user_is_warned() {
        let f = example1();
        let mut s = state(&f, &["CG4"]);
        // The caregiver only owns CG4 (pro r, con not_r) but claims to reject r.
        s.profile.set(0, 0, Sign::Minus);
        let e = f.evaluate(&s);
        let w: Vec<_> = e
            .decision
            .warnings
            .iter()
            .map(|w| (w.user.clone().unwrap(), w.option.clone().unwrap()))
            .collect();
        assert!(w.contains(&("caregiver".into(), "r".into())), "{w:?}");
        // Indifferent to not_r while owning only a con argument of it.
        s.profile.set(0, 1, Sign::Zero);
        let e = f.evaluate(&s);
        let w: Vec<_> = e
            .decision
            .warnings
            .iter()
            .map(|w| (w.user.clone().unwrap(), w.option.clone().unwrap()))
            .collect();
        assert!(w.contains(&("caregiver".into(), "not_r".into())), "{w:?}");
        // The care recipient owns no active argument: not checked.
        assert!(w.iter().all(|(u, _)| u == "caregiver"));
    }

    #[test]
    fn pro_con_by_path_parity() {
        let f = example1();
        let active = activation::closure(&f, &[true; 7], &[]);
        let pc = f.pro_con(&active);
        let t3 = f.qbaf().index_of("T3").unwrap();
        // T3 supports T1 which attacks r: odd → con(r); T1 supports not_r: even → pro(not_r).
        assert!(pc[0].1[t3] && !pc[0].0[t3]);
        assert!(pc[1].0[t3] && !pc[1].1[t3]);
    }

    #[test]
    fn extend_rechecks_structure() {
        let f = example1();
        let err = f
            .extend(
                vec![(
                    crate::qbaf::ArgumentId::parse("X").unwrap(),
                    BaseScore::default(),
                    ArgumentInfo::default(),
                )],
                vec![],
            )
            .unwrap_err();
        assert_eq!(
            err,
            ExtendError::Structure(StructureError::NoPathToOption {
                argument: "X".into()
            })
        );
        let g = f
            .extend(
                vec![(
                    crate::qbaf::ArgumentId::parse("X").unwrap(),
                    BaseScore::default(),
                    ArgumentInfo::default(),
                )],
                vec![(RelationKind::Attack, "X".into(), "CR3".into())],
            )
            .unwrap();
        assert_eq!(g.qbaf().len(), 8);
    }
}
