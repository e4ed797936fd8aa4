//! Layout search: which few of many candidate spheres make a fair world.
//!
//! A fair layout is one where an expert practising one goal rarely passes
//! another sphere on its way, and every sphere is about as hard to reach as
//! any other. `grail calibrate --choose N` calibrates a
//! scenario of candidate spheres (each practised alone, so candidates do not
//! interact and their learned paths can be checked against any subset
//! afterwards) and hands the per-goal figures to [`search`], which returns
//! every set of `N` candidates that meets a [`LayoutRule`], best first. The
//! shipped layout was chosen this way (docs/design.md, "The world";
//! `assets/layout/candidates.toml`).

use super::calibration::{GoalCalibration, spread};
use crate::world::scenario::Sphere;

/// One candidate sphere with its calibration over the seeds.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub name: String,
    pub centre: [f64; 3],
    pub radius: f64,
    /// Median practice trials to the learned threshold (budget + 1 for a
    /// seed that never got there).
    pub median: usize,
    /// Seeds on which it reached the threshold, of `seeds`.
    pub learned: usize,
    pub seeds: usize,
    /// Hand paths of its learned reaches (successes among the last practice
    /// trials), one point per control step.
    pub paths: Vec<Vec<[f64; 3]>>,
}

impl Candidate {
    /// A scenario sphere as a candidate, with its calibration over the seeds
    /// (whose learned paths it takes over).
    pub fn of(sphere: &Sphere, calibration: GoalCalibration) -> Candidate {
        Candidate {
            name: sphere.name.clone(),
            centre: sphere.position,
            radius: sphere.radius,
            median: calibration.median(),
            learned: calibration.learned(),
            seeds: calibration.runs.len(),
            paths: calibration.runs.into_iter().flat_map(|c| c.paths).collect(),
        }
    }
}

/// What a layout must meet.
#[derive(Debug, Clone, Copy)]
pub struct LayoutRule {
    /// Spheres in the layout.
    pub size: usize,
    /// Largest median over smallest median, at most.
    pub max_spread: f64,
    /// Share of a member's learned paths passing another member, below this.
    pub max_touch: f64,
    /// Centres at least this far apart, metres.
    pub min_distance: f64,
    /// Share of seeds on which every member reached the threshold, at least.
    pub min_learned: f64,
    /// The hand's radius: a path passes a sphere when a point of it is
    /// closer to the centre than hand radius + sphere radius.
    pub hand_radius: f64,
}

/// One set of candidates meeting the rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Indices into the candidates, in candidate order.
    pub members: Vec<usize>,
    /// Largest over smallest member median.
    pub spread: f64,
    /// The largest share, over members, of learned paths passing another
    /// member.
    pub worst_touch: f64,
    pub sum_of_medians: usize,
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// For every candidate and each of its paths, the other candidates it
/// passes.
fn passes(candidates: &[Candidate], hand_radius: f64) -> Vec<Vec<Vec<usize>>> {
    candidates
        .iter()
        .enumerate()
        .map(|(g, c)| {
            c.paths
                .iter()
                .map(|path| {
                    (0..candidates.len())
                        .filter(|&o| {
                            let (centre, reach) =
                                (&candidates[o].centre, candidates[o].radius + hand_radius);
                            o != g && path.iter().any(|p| distance(p, centre) < reach)
                        })
                        .collect()
                })
                .collect()
        })
        .collect()
}

/// Share of `g`'s paths passing any of `others` (0 for a goal without paths).
fn touch_share(passed: &[Vec<usize>], others: &[usize]) -> f64 {
    if passed.is_empty() {
        return 0.0;
    }
    let hit = passed
        .iter()
        .filter(|p| p.iter().any(|o| others.contains(o)))
        .count();
    hit as f64 / passed.len() as f64
}

/// Every layout of `rule.size` candidates meeting `rule`, best first:
/// smallest spread, then smallest worst touch share, then smallest sum of
/// medians, then candidate order.
pub fn search(candidates: &[Candidate], rule: &LayoutRule) -> Vec<Layout> {
    let passed = passes(candidates, rule.hand_radius);
    let eligible: Vec<usize> = (0..candidates.len())
        .filter(|&i| {
            let c = &candidates[i];
            c.seeds > 0 && c.learned as f64 >= rule.min_learned * c.seeds as f64 - 1e-9
        })
        .collect();
    let pair_ok = |p: usize, q: usize| {
        distance(&candidates[p].centre, &candidates[q].centre) >= rule.min_distance
            && touch_share(&passed[p], &[q]) < rule.max_touch
            && touch_share(&passed[q], &[p]) < rule.max_touch
    };
    let mut by_median = eligible.clone();
    by_median.sort_by_key(|&i| (candidates[i].median, i));
    let mut found = Vec::new();
    for (k, &easiest) in by_median.iter().enumerate() {
        let limit = rule.max_spread * candidates[easiest].median.max(1) as f64;
        let window: Vec<usize> = by_median[k + 1..]
            .iter()
            .copied()
            .filter(|&i| candidates[i].median as f64 <= limit + 1e-9 && pair_ok(easiest, i))
            .collect();
        extend(
            &mut vec![easiest],
            &window,
            rule,
            &pair_ok,
            &mut |members| {
                let worst = members
                    .iter()
                    .map(|&g| {
                        let others: Vec<usize> =
                            members.iter().copied().filter(|&o| o != g).collect();
                        touch_share(&passed[g], &others)
                    })
                    .fold(0.0, f64::max);
                if worst < rule.max_touch {
                    let medians: Vec<usize> =
                        members.iter().map(|&g| candidates[g].median).collect();
                    let mut sorted = members.to_vec();
                    sorted.sort_unstable();
                    found.push(Layout {
                        members: sorted,
                        spread: spread(&medians),
                        worst_touch: worst,
                        sum_of_medians: medians.iter().sum(),
                    });
                }
            },
        );
    }
    // Each set is found once: from its easiest member, in window order.
    found.sort_by(|a, b| {
        a.spread
            .total_cmp(&b.spread)
            .then(a.worst_touch.total_cmp(&b.worst_touch))
            .then(a.sum_of_medians.cmp(&b.sum_of_medians))
            .then(a.members.cmp(&b.members))
    });
    found
}

/// Grow `members` by candidates of `window` compatible with all of them,
/// calling `done` on every set of full size.
fn extend(
    members: &mut Vec<usize>,
    window: &[usize],
    rule: &LayoutRule,
    pair_ok: &dyn Fn(usize, usize) -> bool,
    done: &mut dyn FnMut(&[usize]),
) {
    if members.len() == rule.size {
        done(members);
        return;
    }
    if members.len() + window.len() < rule.size {
        return;
    }
    for (j, &c) in window.iter().enumerate() {
        let rest: Vec<usize> = window[j + 1..]
            .iter()
            .copied()
            .filter(|&d| pair_ok(c, d))
            .collect();
        members.push(c);
        extend(members, &rest, rule, pair_ok, done);
        members.pop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn candidate(name: &str, centre: [f64; 3], median: usize) -> Candidate {
        Candidate {
            name: name.into(),
            centre,
            radius: 0.03,
            median,
            learned: 20,
            seeds: 20,
            paths: vec![],
        }
    }

    /// p at the origin, q and r 0.2 m from it along x and y, all at 30.
    fn p_q_r() -> Vec<Candidate> {
        vec![
            candidate("p", [0.0, 0.0, 0.0], 30),
            candidate("q", [0.2, 0.0, 0.0], 30),
            candidate("r", [0.0, 0.2, 0.0], 30),
        ]
    }

    fn members(found: &[Layout]) -> Vec<Vec<usize>> {
        found.iter().map(|l| l.members.clone()).collect()
    }

    fn rule(size: usize) -> LayoutRule {
        LayoutRule {
            size,
            max_spread: 1.5,
            max_touch: 0.10,
            min_distance: 0.08,
            min_learned: 0.9,
            hand_radius: 0.02,
        }
    }

    #[test]
    fn the_tightest_spread_wins_and_a_too_hard_candidate_is_left_out() {
        let c = vec![
            candidate("p", [0.0, 0.0, 0.0], 30),
            candidate("q", [0.1, 0.0, 0.0], 35),
            candidate("r", [0.2, 0.0, 0.0], 40),
            candidate("s", [0.3, 0.0, 0.0], 100),
        ];
        let found = search(&c, &rule(2));
        // p–q 35/30, q–r 40/35, p–r 40/30; s is more than 1.5 × anyone.
        assert_eq!(members(&found), vec![vec![1, 2], vec![0, 1], vec![0, 2]]);
        assert!((found[0].spread - 40.0 / 35.0).abs() < 1e-12);
        assert_eq!(found[0].sum_of_medians, 75);
    }

    #[test]
    fn centres_too_close_and_seeds_not_learned_are_refused() {
        let mut c = vec![
            candidate("p", [0.0, 0.0, 0.0], 30),
            candidate("near", [0.05, 0.0, 0.0], 30),
            candidate("far", [0.0, 0.2, 0.0], 30),
        ];
        c[2].learned = 17; // 17 of 20 < 90 %
        assert!(search(&c, &rule(2)).is_empty());
        c[2].learned = 18;
        let found = search(&c, &rule(2));
        assert_eq!(members(&found), vec![vec![0, 2], vec![1, 2]]);
    }

    #[test]
    fn a_path_through_another_member_counts_against_the_set() {
        // p's learned reaches: 1 of 5 passes q (20 % ≥ 10 %), none passes r.
        let mut c = p_q_r();
        let clear = vec![[0.0, 0.0, -0.1], [0.0, 0.0, 0.0]];
        let through_q = vec![[0.19, 0.0, 0.0], [0.0, 0.0, 0.0]];
        c[0].paths = vec![
            clear.clone(),
            clear.clone(),
            clear.clone(),
            clear,
            through_q,
        ];
        let found = search(&c, &rule(2));
        assert_eq!(members(&found), vec![vec![0, 2], vec![1, 2]]);
        // Four of five clear would pass at a looser rule, with that share.
        let loose = LayoutRule {
            max_touch: 0.25,
            ..rule(3)
        };
        let found = search(&c, &loose);
        assert_eq!(found.len(), 1);
        assert!((found[0].worst_touch - 0.2).abs() < 1e-12);
    }

    #[test]
    fn shares_that_pass_each_pair_can_fail_the_set() {
        // p passes q on 1 path of 16 and r on another: 6.25 % against each
        // alone, 12.5 % against the set {q, r}.
        let mut c = p_q_r();
        let clear = vec![[0.0, 0.0, -0.1]];
        c[0].paths = vec![clear; 14];
        c[0].paths.push(vec![[0.19, 0.0, 0.0]]);
        c[0].paths.push(vec![[0.0, 0.19, 0.0]]);
        assert_eq!(search(&c, &rule(2)).len(), 3);
        assert!(search(&c, &rule(3)).is_empty());
        let loose = LayoutRule {
            max_touch: 0.13,
            ..rule(3)
        };
        assert!((search(&c, &loose)[0].worst_touch - 0.125).abs() < 1e-12);
    }

    #[test]
    fn a_size_beyond_the_candidates_finds_nothing() {
        let c = vec![
            candidate("p", [0.0, 0.0, 0.0], 30),
            candidate("q", [0.2, 0.0, 0.0], 30),
        ];
        assert!(search(&c, &rule(3)).is_empty());
        assert!(search(&[], &rule(1)).is_empty());
    }

    #[test]
    fn the_touch_reach_is_hand_plus_sphere_radius() {
        let passed = passes(
            &[
                Candidate {
                    paths: vec![vec![[0.049, 0.0, 0.0]], vec![[0.051, 0.0, 0.0]]],
                    ..candidate("p", [1.0, 1.0, 1.0], 30)
                },
                candidate("q", [0.0, 0.0, 0.0], 30),
            ],
            0.02,
        );
        assert_eq!(passed[0], vec![vec![1], vec![]]);
        assert!((touch_share(&passed[0], &[1]) - 0.5).abs() < 1e-12);
        assert_eq!(touch_share(&passed[1], &[0]), 0.0);
    }
}
