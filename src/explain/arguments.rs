//! Argument attributions of a MUP-QBAF decision: for each option and each active argument, its
//! removal-based contribution σ_o(active) − σ_o(active without it) (the argument alone is removed,
//! with its relations; nothing is re-derived) and its Shapley value over arguments (QBAF-Py's
//! argument contribution functions, applied to the options).
//!
//! The Shapley game for option o: players are the active non-option arguments with a path to some
//! option through active arguments (the others are null players and get exactly 0); the value of a
//! coalition S is σ_o with the players outside S removed. Efficiency: the values of one option sum
//! to σ_o(active) − σ_o(no player), the `baseline`. Exact up to [`EXACT_ARGUMENTS`] players
//! (2^n passes of the acyclic framework), sampled beyond over random permutations with a fixed seed
//! and a standard error per value, like RAE's sampler.

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_pcg::Pcg64;

use super::{ExplainOptions, Method};
use crate::mup::{Evaluation, MupFramework, State};
use crate::qbaf::incremental::Propagator;
use crate::qbaf::interrupt::interrupted;
use crate::qbaf::semantics::Semantics;
use crate::with_semantics;

/// Exact Shapley values up to this many reaching active arguments (2^16 passes per decision).
pub const EXACT_ARGUMENTS: usize = 16;
/// The sampler draws at least this many permutations before trusting its standard errors.
const MIN_PERMUTATIONS: u64 = 128;
/// And at most this many.
pub const MAX_PERMUTATIONS: u64 = 20_000;
/// The most work the sampler may take (`explain::cost`'s units, like RAE's
/// [`super::rae::MAX_SAMPLE_WORK`]): it stops there with fewer permutations, their count and the
/// standard errors saying how precise the values are.
pub const MAX_SAMPLE_WORK: u64 = 40_000_000;
/// Permutations per batch between two checks of the stopping rule.
const BATCH: u64 = 64;

/// One active argument's contributions, option by option (in option order).
#[derive(Clone, Debug, PartialEq)]
pub struct ArgumentAttribution {
    /// Argument index.
    pub argument: usize,
    pub id: String,
    /// Who raised it (a user id, `task`), as the framework says.
    pub owner: Option<String>,
    /// σ_o(active) − σ_o(active \ {argument}).
    pub removal: Vec<f64>,
    /// Shapley value over arguments.
    pub shapley: Vec<f64>,
    /// Standard errors of the sampled Shapley values.
    pub std_error: Option<Vec<f64>>,
}

/// Argument attributions of every active non-option argument, in framework order.
#[derive(Clone, Debug, PartialEq)]
pub struct ArgumentAttributions {
    /// Option ids, the order of every per-option vector.
    pub options: Vec<String>,
    pub method: Method,
    /// Permutations drawn (0 when exact).
    pub samples: u64,
    /// σ_o with every player removed: Σ shapley_o = σ_o − baseline_o.
    pub baseline: Vec<f64>,
    pub items: Vec<ArgumentAttribution>,
}

/// Removal contributions and Shapley values over arguments for every option of `evaluation`.
pub fn attribute_arguments(
    framework: &MupFramework,
    state: &State,
    evaluation: &Evaluation,
    opts: &ExplainOptions,
) -> ArgumentAttributions {
    attribute_arguments_with(framework, state, evaluation, opts, EXACT_ARGUMENTS)
}

/// [`attribute_arguments`], exact up to `exact_limit` players (tests force the sampler with 0).
pub fn attribute_arguments_with(
    framework: &MupFramework,
    state: &State,
    evaluation: &Evaluation,
    opts: &ExplainOptions,
    exact_limit: usize,
) -> ArgumentAttributions {
    with_semantics!(state.semantics, S => attribute_with::<S>(framework, state, evaluation, opts, exact_limit))
}

fn attribute_with<S: Semantics>(
    framework: &MupFramework,
    state: &State,
    evaluation: &Evaluation,
    opts: &ExplainOptions,
    exact_limit: usize,
) -> ArgumentAttributions {
    let t = framework.topology();
    let n_args = framework.qbaf().len();
    let option_pos: Vec<usize> = framework.options().iter().map(|&o| t.position(o)).collect();
    let m = option_pos.len();
    let active = &evaluation.active;
    let reach = t.reaching(framework.options(), |a| active[a]);
    let listed: Vec<usize> = (0..n_args)
        .filter(|&a| active[a] && !framework.is_option(a))
        .collect();
    let players: Vec<usize> = listed.iter().copied().filter(|&a| reach[a]).collect();
    let player_pos: Vec<usize> = players.iter().map(|&a| t.position(a)).collect();
    let mut pr = Propagator::<S>::new(
        t,
        t.to_positions(&state.base),
        t.to_positions(&evaluation.active),
    );
    let options =
        |pr: &Propagator<S>| -> Vec<f64> { option_pos.iter().map(|&p| pr.sigma[p]).collect() };
    let full = options(&pr);
    // Each removal changes only what lies downstream of the argument; it is taken back at once.
    let mut removal: Vec<Vec<f64>> = Vec::with_capacity(listed.len());
    for &a in &listed {
        if interrupted() {
            // Cut short: the caller drops the result (qbaf::interrupt).
            removal.push(vec![0.0; m]);
            continue;
        }
        let p = t.position(a);
        pr.mark();
        pr.set_active(p, false);
        let v = options(&pr);
        pr.active[p] = true;
        pr.restore();
        removal.push((0..m).map(|o| full[o] - v[o]).collect());
    }
    // From here on the players start switched off: the game's empty coalition.
    let mut empty = pr.active.clone();
    for &p in &player_pos {
        empty[p] = false;
    }
    pr.reset(empty);
    let baseline = options(&pr);
    let n = players.len();
    let (shapley, std_error, samples) = if n == 0 || n <= exact_limit.min(EXACT_ARGUMENTS) {
        (exact(&mut pr, &player_pos, &option_pos), None, 0)
    } else {
        let (mean, se, drawn) = sampled(&mut pr, &player_pos, &option_pos, opts);
        (mean, Some(se), drawn)
    };
    let slot: std::collections::HashMap<usize, usize> =
        players.iter().enumerate().map(|(k, &a)| (a, k)).collect();
    let items = listed
        .iter()
        .zip(removal)
        .map(|(&a, removal)| {
            let k = slot.get(&a).copied();
            let pick = |v: &[Vec<f64>]| k.map_or(vec![0.0; m], |k| v[k].clone());
            ArgumentAttribution {
                argument: a,
                id: framework.qbaf().id(a).to_string(),
                owner: framework.info(a).owner.clone(),
                removal,
                shapley: pick(&shapley),
                std_error: std_error.as_ref().map(|se| pick(se)),
            }
        })
        .collect();
    ArgumentAttributions {
        options: framework
            .option_ids()
            .iter()
            .map(|s| s.to_string())
            .collect(),
        method: if samples > 0 {
            Method::Sampled
        } else {
            Method::Exact
        },
        samples,
        baseline,
        items,
    }
}

/// Exact Shapley values: φ_i = Σ_{S ∌ i} w(|S|)·(v(S ∪ {i}) − v(S)), w(s) = s!(n−s−1)!/n!. The
/// coalitions are visited in Gray-code order, so each differs from the last by one player and
/// costs only what that player moves. `pr` starts (and ends) with every player off.
fn exact<S: Semantics>(
    pr: &mut Propagator<S>,
    player_pos: &[usize],
    option_pos: &[usize],
) -> Vec<Vec<f64>> {
    let n = player_pos.len();
    let m = option_pos.len();
    let size = 1usize << n;
    let mut v = vec![Vec::new(); size];
    v[0] = option_pos.iter().map(|&p| pr.sigma[p]).collect();
    let mut gray = 0usize;
    for i in 1..size {
        if i % 8 == 0 && interrupted() {
            // Cut short: the caller drops the result (qbaf::interrupt).
            return vec![vec![0.0; m]; n];
        }
        let j = i.trailing_zeros() as usize;
        gray ^= 1 << j;
        pr.set_active(player_pos[j], gray >> j & 1 == 1);
        v[gray] = option_pos.iter().map(|&p| pr.sigma[p]).collect();
    }
    let mut w = vec![0.0; n.max(1)];
    let mut binom = 1.0f64; // C(n−1, s)
    for (s, ws) in w.iter_mut().enumerate().take(n) {
        *ws = 1.0 / (n as f64 * binom);
        binom = binom * (n - 1 - s) as f64 / (s + 1) as f64;
    }
    let mut phi = vec![vec![0.0; m]; n];
    for (mask, vm) in v.iter().enumerate() {
        let s = (mask as u64).count_ones() as usize;
        for (i, phi_i) in phi.iter_mut().enumerate() {
            if mask >> i & 1 == 0 {
                let with_i = &v[mask | 1 << i];
                for o in 0..m {
                    phi_i[o] += w[s] * (with_i[o] - vm[o]);
                }
            }
        }
    }
    phi
}

/// Mean and standard error per player and option, and the permutations drawn.
type Estimates = (Vec<Vec<f64>>, Vec<Vec<f64>>, u64);

/// Permutation sampling: mean marginal contribution and its standard error per player and option.
/// Each permutation switches the players on one by one from the empty coalition, each step
/// costing only what that player moves, then takes them all back.
fn sampled<S: Semantics>(
    pr: &mut Propagator<S>,
    player_pos: &[usize],
    option_pos: &[usize],
    opts: &ExplainOptions,
) -> Estimates {
    let n = player_pos.len();
    let m = option_pos.len();
    let mut rng = Pcg64::seed_from_u64(opts.seed);
    let mut sum = vec![vec![0.0; m]; n];
    let mut sq = vec![vec![0.0; m]; n];
    let target = opts.samples.map(|s| s.clamp(2, MAX_PERMUTATIONS));
    let mut drawn = 0u64;
    let mut order: Vec<usize> = (0..n).collect();
    let se = |sum: &[Vec<f64>], sq: &[Vec<f64>], k: u64| -> Vec<Vec<f64>> {
        let k = k as f64;
        sum.iter()
            .zip(sq)
            .map(|(s, q)| {
                s.iter()
                    .zip(q)
                    .map(|(&s, &q)| {
                        let mean = s / k;
                        ((q / k - mean * mean).max(0.0) / (k - 1.0).max(1.0)).sqrt()
                    })
                    .collect()
            })
            .collect()
    };
    let empty: Vec<f64> = option_pos.iter().map(|&p| pr.sigma[p]).collect();
    // The empty coalition, put back after each permutation by a copy (an undo log of a long
    // permutation on a large framework would hold every strength many times over).
    let (empty_active, empty_sigma) = (pr.active.clone(), pr.sigma.clone());
    let mut prev = vec![0.0; m];
    let start = pr.work;
    'draws: loop {
        for _ in 0..BATCH {
            order.shuffle(&mut rng);
            prev.copy_from_slice(&empty);
            for &i in &order {
                // Every step: one may move most of a large framework.
                if interrupted() {
                    break 'draws;
                }
                pr.set_active(player_pos[i], true);
                for o in 0..m {
                    let next = pr.sigma[option_pos[o]];
                    let d = next - prev[o];
                    sum[i][o] += d;
                    sq[i][o] += d * d;
                    prev[o] = next;
                }
            }
            pr.active.copy_from_slice(&empty_active);
            pr.sigma.copy_from_slice(&empty_sigma);
            drawn += 1;
            if drawn >= 2 && pr.work.saturating_sub(start) >= MAX_SAMPLE_WORK {
                break 'draws;
            }
        }
        let done = match target {
            Some(t) => drawn >= t,
            None => {
                drawn >= MAX_PERMUTATIONS
                    || (drawn >= MIN_PERMUTATIONS
                        && se(&sum, &sq, drawn)
                            .iter()
                            .flatten()
                            .all(|&e| e <= opts.target_std_error))
            }
        };
        if done {
            break;
        }
    }
    let drawn_f = drawn.max(1) as f64;
    let mean = sum
        .iter()
        .map(|s| s.iter().map(|&x| x / drawn_f).collect())
        .collect();
    (mean, se(&sum, &sq, drawn.max(1)), drawn)
}
