//! Every heavy core computation stops at its interrupt (issue 21): each kind runs on a framework
//! of the largest admitted size (10,000 arguments, 50,000 relations) on a thread under an
//! [`Interrupt`]; once it is under way the token is stopped, and the computation must return
//! within 100 ms, using less than 100 ms of its thread's CPU after the stop.

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};

use crate::analysis::combinations;
use crate::explain::{self, ExplainOptions};
use crate::mup::{ArgumentInfo, MupFramework, Profile, Sign, State, TiePolicy};
use crate::picture::{Contributions, Edge, Node, Picture};
use crate::qbaf::interrupt::{Interrupt, Interrupted};
use crate::qbaf::{Qbaf, RelationKind, SemanticsKind};

fn cpu_of(clock: libc::clockid_t) -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes into the timespec it is given and nothing else.
    let rc = unsafe { libc::clock_gettime(clock, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// The CPU clock of the calling thread, readable from other threads while it lives.
fn own_clock() -> libc::clockid_t {
    let mut clock: libc::clockid_t = 0;
    // SAFETY: pthread_self is the calling thread; the call writes the clock id only.
    let rc = unsafe { libc::pthread_getcpuclockid(libc::pthread_self(), &mut clock) };
    assert_eq!(rc, 0, "pthread_getcpuclockid");
    clock
}

/// Runs `f` on a thread under a token, stops the token after `after`, and checks that `f` was
/// still running then, returned within 100 ms of the stop, and used under 100 ms of its thread's
/// CPU after it.
fn stops<T: Send>(what: &str, after: Duration, f: impl FnOnce() -> T + Send) {
    let token = Interrupt::new();
    let (clock_tx, clock_rx) = std::sync::mpsc::channel();
    std::thread::scope(|s| {
        let t = token.clone();
        // A pool of its own: on a shared one a stopped thread may be lent to other tests' jobs.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("a thread pool");
        let worker = s.spawn(move || {
            pool.install(|| {
                let _ = clock_tx.send(own_clock());
                let out = t.run(f).map(|_| ());
                (out, cpu_of(libc::CLOCK_THREAD_CPUTIME_ID))
            })
        });
        let clock = clock_rx.recv().expect("the worker started");
        std::thread::sleep(after);
        token.stop();
        let stopped = Instant::now();
        let cpu_at_stop = cpu_of(clock);
        let (out, cpu_at_end) = worker.join().expect("the computation panicked");
        let wall = stopped.elapsed();
        assert_eq!(
            out,
            Err(Interrupted),
            "{what}: finished before the stop; give it more work"
        );
        let cpu = cpu_at_end.saturating_sub(cpu_at_stop);
        // The measure is the CPU after the stop. The wall time also counts waiting for a
        // core, which on a loaded machine (a CI host, several builds) is most of it: it is held
        // to 100 ms only when the machine is not oversubscribed.
        let busy = std::fs::read_to_string("/proc/loadavg")
            .ok()
            .and_then(|l| l.split_whitespace().next()?.parse::<f64>().ok())
            .is_some_and(|load| {
                load > std::thread::available_parallelism().map_or(1.0, |n| n.get() as f64)
            });
        let wall_limit = Duration::from_millis(if busy { 2_000 } else { 100 });
        assert!(
            cpu < Duration::from_millis(100) && wall < wall_limit,
            "{what}: returned {wall:?} after the stop, with {cpu:?} of its thread's CPU"
        );
    });
}

/// A random acyclic MUP-QBAF: options 0 and 1, every other argument attacks or supports up to
/// `per` earlier ones (its first relation always, so every argument reaches an option), all
/// active.
pub(crate) fn framework(n: usize, per: usize, seed: u64) -> (MupFramework, State) {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let ids: Vec<String> = (0..n).map(|i| format!("a{i}")).collect();
    let mut b = Qbaf::builder();
    for id in &ids {
        b = b.argument(id, rng.random_range(0.05..0.95)).expect("valid");
    }
    let mut seen = std::collections::HashSet::new();
    for i in 2..n {
        for _ in 0..per {
            let j = rng.random_range(0..i);
            if !seen.insert((i, j)) {
                continue;
            }
            let kind = if rng.random_bool(0.5) {
                RelationKind::Attack
            } else {
                RelationKind::Support
            };
            b = b.relation(kind, &ids[i], &ids[j]).expect("a new pair");
        }
    }
    let q = b.build();
    let f = MupFramework::new(
        q,
        vec![0, 1],
        vec![ArgumentInfo::default(); n],
        vec!["u".into()],
    )
    .expect("every argument reaches an option");
    let mut profile = Profile::new(vec!["u".into()], 2);
    profile.set(0, 0, Sign::Plus);
    let state = State {
        explicit: vec![true; n],
        base: f.qbaf().base_scores().to_vec(),
        profile,
        semantics: SemanticsKind::QuadraticEnergy,
        tie_policy: TiePolicy::default(),
    };
    (f, state)
}

const LARGE: usize = 10_000;
/// Relations per argument of the large framework: about 50,000 in all.
const PER: usize = 5;
const UNDER_WAY: Duration = Duration::from_millis(300);

#[test]
fn sampled_relation_attributions_stop() {
    let (f, state) = framework(LARGE, PER, 1);
    stops("sampled RAE", UNDER_WAY, || {
        explain::rae::attribute(
            &state.base,
            f.qbaf().relations(),
            0,
            SemanticsKind::QuadraticEnergy,
            &explain::rae::Budget {
                exact_limit: 0,
                target_std_error: 1e-9,
                samples: None,
                seed: 1,
            },
        )
    });
}

#[test]
fn exact_relation_attributions_stop() {
    // 28 relations reach the topic (2^28 coalitions), beside a large rest that reaches it not.
    let (f, state) = framework(LARGE, PER, 2);
    let mut rels: Vec<crate::qbaf::Relation> = f
        .qbaf()
        .relations()
        .iter()
        .filter(|r| r.to > 40 && r.from > 40)
        .copied()
        .collect();
    for k in 0..28 {
        rels.push(crate::qbaf::Relation {
            kind: RelationKind::Support,
            from: 2 + k,
            to: 0,
        });
    }
    stops("exact RAE", UNDER_WAY, || {
        explain::rae::attribute(
            &state.base,
            &rels,
            0,
            SemanticsKind::QuadraticEnergy,
            &explain::rae::Budget {
                exact_limit: 30,
                target_std_error: 0.005,
                samples: None,
                seed: 1,
            },
        )
    });
}

#[test]
fn argument_attributions_and_counterfactuals_stop() {
    let (f, state) = framework(LARGE, PER, 3);
    let e = f.evaluate(&state);
    let opts = ExplainOptions {
        target_std_error: 1e-9,
        ..ExplainOptions::default()
    };
    stops("argument attributions", UNDER_WAY, || {
        explain::arguments::attribute_arguments(&f, &state, &e, &opts)
    });
    stops("counterfactuals", UNDER_WAY, || {
        explain::counterfactuals(&f, &state, &e)
    });
    stops("a whole explanation", UNDER_WAY, || {
        explain::explain_decision(
            &f,
            &state,
            &e,
            f.options(),
            &ExplainOptions {
                counterfactuals: true,
                ..opts.clone()
            },
        )
    });
}

#[test]
fn the_cyclic_solver_stops() {
    // A cycle through every argument: RK4 on 10,000 arguments and 50,000 relations.
    let (f, _) = framework(LARGE, PER, 4);
    let mut rels: Vec<(RelationKind, usize, usize)> = f
        .qbaf()
        .relations()
        .iter()
        .map(|r| (r.kind, r.from, r.to))
        .collect();
    rels.push((RelationKind::Attack, 0, LARGE - 1));
    let t = crate::qbaf::Topology::from_edges(LARGE, rels.iter().copied());
    assert!(!t.is_acyclic());
    let base = f.qbaf().base_scores().to_vec();
    stops("RK4", UNDER_WAY, || {
        t.solve(
            SemanticsKind::QuadraticEnergy,
            &base,
            None,
            &crate::qbaf::SolverOptions {
                epsilon: 1e-300,
                max_steps: u32::MAX,
                ..Default::default()
            },
        )
    });
}

#[test]
fn combination_analyses_stop() {
    let (f, state) = framework(LARGE, PER, 5);
    let e = combinations::Enumeration {
        free: (2..32).collect(),
        removed: Vec::new(),
        conditions: Vec::new(),
    };
    for method in [
        combinations::Method::GrayCode,
        combinations::Method::Factored,
    ] {
        stops("combinations", UNDER_WAY, || {
            combinations::enumerate_with(&f, &state, &e, method, &())
        });
    }
}

/// A picture of a 10,000-argument chain in which every argument also supports an option (the
/// quadratic case of issue 21) plus 40,000 random relations.
fn large_picture() -> Picture {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(6);
    let node = |i: usize| Node {
        id: format!("a{i}"),
        label: Some(format!("Argument {i}, worded at some length")),
        base_score: 0.5,
        strength: Some(0.5),
        active: true,
        option: i == 0,
    };
    let nodes: Vec<Node> = (0..LARGE).map(node).collect();
    let mut edges = Vec::new();
    let edge = |f: usize, t: usize, c: f64| Edge {
        kind: RelationKind::Support,
        from: format!("a{f}"),
        to: format!("a{t}"),
        contribution: Some(c),
    };
    for i in 1..LARGE {
        edges.push(edge(i, i - 1, 0.01));
        if i > 1 {
            edges.push(edge(i, 0, 0.02));
        }
    }
    for _ in 0..30_000 {
        let i = rng.random_range(3..LARGE);
        let j = rng.random_range(1..i - 1);
        edges.push(edge(i, j, rng.random_range(-0.1..0.1)));
    }
    Picture {
        title: "large".into(),
        nodes,
        edges,
        selected: Some("a0".into()),
        summary: String::new(),
        contributions: Contributions::Shown {
            topic: "a0".into(),
            method: "test".into(),
        },
        note: None,
    }
}

#[test]
fn pictures_stop() {
    let p = large_picture();
    stops("layout", Duration::from_millis(150), || {
        p.layout(&crate::picture::layout::Params::default())
    });
    stops("svg", Duration::from_millis(150), || {
        crate::picture::svg::render(&p)
    });
}
