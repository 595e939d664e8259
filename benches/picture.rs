//! Picture benchmarks (issue 12): layout (layers, barycentre sweeps, coordinates) and the whole
//! SVG (layout included) of the frailty framework with every argument active and its exact RAE,
//! and of generated MUP-QBAFs of 200 and 2,000 arguments (two options; each argument attacks or
//! supports an option or an earlier argument, a third of them a second one).
//!
//! `cargo bench --bench picture`; figures go to BENCHMARKS.md ("## Pictures").

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group};
use mupqbaf::api::picture::{Format, framework_picture};
use mupqbaf::explain::{ExplainOptions, explain_decision};
use mupqbaf::picture::layout::Params;
use mupqbaf::picture::{Contributions, Edge, Node, Picture};
use mupqbaf::qbaf::RelationKind;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
mod common;

/// A generated picture of `n` arguments with random scores and contributions.
fn generated(n: usize) -> Picture {
    let mut rng = Pcg64Mcg::seed_from_u64(12);
    let mut nodes = vec![
        Node {
            id: "r".into(),
            label: Some("Repeat the test".into()),
            base_score: 0.5,
            strength: Some(0.4),
            active: true,
            option: true,
        },
        Node {
            id: "not_r".into(),
            label: Some("Do not repeat the test".into()),
            base_score: 0.5,
            strength: Some(0.6),
            active: true,
            option: true,
        },
    ];
    let mut edges = Vec::new();
    for i in 0..n - 2 {
        let id = format!("A{i}");
        nodes.push(Node {
            id: id.clone(),
            label: Some(format!(
                "Argument {i}: an observation or preference worded at some length"
            )),
            base_score: rng.random_range(0.0..1.0),
            strength: Some(rng.random_range(0.0..1.0)),
            active: rng.random_range(0..10) > 0,
            option: false,
        });
        let edge = |to: String, rng: &mut Pcg64Mcg| Edge {
            kind: if rng.random_bool(0.5) {
                RelationKind::Attack
            } else {
                RelationKind::Support
            },
            from: id.clone(),
            to,
            contribution: Some(rng.random_range(-0.2..0.2)),
        };
        let to = if i < n / 5 {
            ["r", "not_r"][rng.random_range(0..2)].to_string()
        } else {
            format!("A{}", rng.random_range(0..i))
        };
        edges.push(edge(to, &mut rng));
        if i > n / 5 && rng.random_range(0..3) == 0 {
            let to = format!("A{}", rng.random_range(0..i));
            edges.push(edge(to, &mut rng));
        }
    }
    Picture {
        title: format!("{n} arguments"),
        nodes,
        edges,
        selected: Some("not_r".into()),
        summary: "The robot chose not_r.".into(),
        contributions: Contributions::Shown {
            topic: "not_r".into(),
            method: "generated".into(),
        },
        note: None,
    }
}

fn pictures(c: &mut Criterion) {
    let (f, state) = common::frailty_scenario_2(|_| true);
    let e = f.evaluate(&state);
    let ex = explain_decision(&f, &state, &e, f.options(), &ExplainOptions::default());
    let frailty = framework_picture("frailty", &f, &state, &e, &e.decision, Ok(&ex));
    let mut cases = vec![(frailty.nodes.len(), frailty)];
    for n in [200, 2_000] {
        cases.push((n, generated(n)));
    }
    let params = Params::default();
    let mut g = c.benchmark_group("picture");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    for (n, p) in &cases {
        g.bench_with_input(BenchmarkId::new("layout", n), p, |b, p| {
            b.iter(|| black_box(p.layout(&params)))
        });
        g.bench_with_input(BenchmarkId::new("svg", n), p, |b, p| {
            b.iter(|| black_box(Format::Svg.render(p)))
        });
        let (l, _) = p.layout(&params);
        eprintln!(
            "{n} arguments: {} relations, crossings {} (input order {}), canvas {:.0}x{:.0}, svg {} bytes",
            p.edges.len(),
            l.crossings,
            l.initial_crossings,
            l.width,
            l.height,
            Format::Svg.render(p).len()
        );
    }
    g.finish();
}

/// A chain of `n` arguments in which each supports the one before it and attacks the option `r`
/// (the case that grew quadratically: every argument's edge to the option spans the chain), all
/// active, with contributions.
fn chain(n: usize) -> Picture {
    let mut nodes = vec![Node {
        id: "r".into(),
        label: Some("Repeat the test".into()),
        base_score: 0.5,
        strength: Some(0.4),
        active: true,
        option: true,
    }];
    let mut edges = Vec::new();
    for i in 1..n {
        nodes.push(Node {
            id: format!("A{i}"),
            label: Some(format!(
                "Argument {i}: an observation worded at some length"
            )),
            base_score: 0.5,
            strength: Some(0.5),
            active: true,
            option: false,
        });
        if i > 1 {
            edges.push(Edge {
                kind: RelationKind::Support,
                from: format!("A{i}"),
                to: format!("A{}", i - 1),
                contribution: Some(0.001 * i as f64),
            });
        }
        edges.push(Edge {
            kind: RelationKind::Attack,
            from: format!("A{i}"),
            to: "r".into(),
            contribution: Some(-0.002 * i as f64),
        });
    }
    Picture {
        title: format!("chain of {n}"),
        nodes,
        edges,
        selected: Some("r".into()),
        summary: "The robot chose r.".into(),
        contributions: Contributions::Shown {
            topic: "r".into(),
            method: "generated".into(),
        },
        note: None,
    }
}

/// Peak resident memory of this process so far, in MB.
fn peak_mb() -> f64 {
    // SAFETY: getrusage fills the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    u.ru_maxrss as f64 / 1024.0
}

/// Pictures at size (issue 21): chains of 1,000, 3,000 and 10,000 arguments drawn whole (SVG,
/// layout included) and focused (`Picture::focused`); prints bytes and the process's peak memory
/// after each case (sizes grow, so each peak is that case's).
fn chains(c: &mut Criterion) {
    let mut g = c.benchmark_group("picture_chain");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    for n in [1_000usize, 3_000, 10_000] {
        let p = chain(n);
        let focused = p.focused(mupqbaf::picture::FOCUS_NODES);
        let before = peak_mb();
        let svg = Format::Svg.render(&p);
        eprintln!(
            "chain {n}: whole svg {} bytes, peak {:.0} MB (before {before:.0} MB); focused svg {} bytes ({} nodes)",
            svg.len(),
            peak_mb(),
            Format::Svg.render(&focused).len(),
            focused.nodes.len()
        );
        drop(svg);
        g.bench_with_input(BenchmarkId::new("svg_all", n), &p, |b, p| {
            b.iter(|| black_box(Format::Svg.render(p)))
        });
        g.bench_with_input(BenchmarkId::new("svg_focused", n), &p, |b, p| {
            b.iter(|| black_box(Format::Svg.render(&p.focused(mupqbaf::picture::FOCUS_NODES))))
        });
    }
    g.finish();
}

/// `MUPQBAF_PEAK_CHAIN=N`: draws the chain of N arguments once, whole and focused, prints the
/// sizes and this process's peak memory, and exits: one case per process, so each peak is that
/// case's alone (run under `/usr/bin/time -v`; N=0 gives the process's floor).
fn peak_of_one_chain() -> bool {
    let Some(n) = std::env::var("MUPQBAF_PEAK_CHAIN")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    else {
        return false;
    };
    let floor = peak_mb();
    if n == 0 {
        println!("floor: peak {floor:.1} MB");
        return true;
    }
    let p = chain(n);
    let start = std::time::Instant::now();
    let svg = Format::Svg.render(&p);
    let whole = start.elapsed();
    let bytes = svg.len();
    drop(svg);
    let after_whole = peak_mb();
    let start = std::time::Instant::now();
    let focused = Format::Svg.render(&p.focused(mupqbaf::picture::FOCUS_NODES));
    println!(
        "chain {n}: whole svg {bytes} bytes in {whole:?}, focused svg {} bytes in {:?}; \
         peak {floor:.1} MB before drawing, {after_whole:.1} MB after the whole svg, {:.1} MB at the end",
        focused.len(),
        start.elapsed(),
        peak_mb()
    );
    true
}

criterion_group!(benches, pictures, chains);

fn main() {
    if peak_of_one_chain() {
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
