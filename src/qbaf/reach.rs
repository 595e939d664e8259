//! Reachability: which arguments have a path to a set of targets. The one home of the rule behind
//! the structure check (every non-option argument has a path to an option, SPEC §3), the combination
//! analysis (free arguments cut off from every option by `remove` are ignored, SPEC §7),
//! counterfactuals (active arguments cut off by inactive ones cannot change a decision) and RAE
//! (a relation (a, b) has a path to the topic when b is the topic or reaches it, SPEC §6).

use super::solve::Topology;

impl Topology {
    /// By argument index: `reach[a]` is true when `a` is one of `targets` or has a path (along attacks
    /// and supports) to one, every argument on the path, `a` and the target included, admitted by
    /// `through` (by argument index). O(|A| + |R|); cyclic graphs work too.
    pub fn reaching(&self, targets: &[usize], through: impl Fn(usize) -> bool) -> Vec<bool> {
        let mut reach = vec![false; self.len()]; // by position
        let mut stack = Vec::with_capacity(self.len());
        for &a in targets {
            let p = self.position(a);
            if !reach[p] && through(a) {
                reach[p] = true;
                stack.push(p);
            }
        }
        while let Some(p) = stack.pop() {
            for &q in self.attackers(p).iter().chain(self.supporters(p)) {
                let q = q as usize;
                if !reach[q] && through(self.order()[q] as usize) {
                    reach[q] = true;
                    stack.push(q);
                }
            }
        }
        self.to_arguments(&reach)
    }
}

#[cfg(test)]
mod tests {
    use crate::qbaf::RelationKind::{Attack, Support};
    use crate::qbaf::{Qbaf, Topology};

    /// t ← a ← b, t ← c, d → e (unrelated), and a cycle x → y → x → t.
    fn graph() -> Qbaf {
        Qbaf::of(
            &["t", "a", "b", "c", "d", "e", "x", "y"],
            &[
                (Attack, "a", "t"),
                (Support, "b", "a"),
                (Support, "c", "t"),
                (Attack, "d", "e"),
                (Attack, "x", "y"),
                (Attack, "y", "x"),
                (Support, "x", "t"),
            ],
        )
    }

    #[test]
    fn paths_to_the_targets() {
        let q = graph();
        let t = Topology::new(&q);
        //          t     a     b     c     d      e      x     y
        let all = [true, true, true, true, false, false, true, true];
        assert_eq!(t.reaching(&[0], |_| true), all);
        // Through a filter: cutting a cuts b off, not c.
        let got = t.reaching(&[0], |v| v != 1);
        assert_eq!(got, [true, false, false, true, false, false, true, true]);
        // A target the filter rejects reaches nothing, not even itself.
        assert_eq!(t.reaching(&[0], |v| v != 0), [false; 8]);
        // Several targets; no targets.
        assert_eq!(
            t.reaching(&[1, 5], |_| true),
            [false, true, true, false, true, true, false, false]
        );
        assert_eq!(t.reaching(&[], |_| true), [false; 8]);
    }
}
