//! M-GRAIL, the paper's plain version, in one file: every part of the learner
//! written out top to bottom, to be read in one sitting (CleanRL style).
//!
//! ```sh
//! cargo run --release --example one_file -- --scenario interdependent \
//!     --seed 1 --trials 400 --out runs/one-file
//! ```
//!
//! An iCub arm faces six spheres; a sphere lights when the hand touches it
//! while its precondition holds (other spheres lit, a context feature), and
//! stays lit until the epoch ends. Each sphere is a goal with its own expert,
//! an actor-critic that learns to reach it from its own reward. Before each
//! trial the selector chooses which goal to practise: it values goals by the
//! intrinsic reward (the rise in competence) that practising them brings, and,
//! being M-GRAIL, by the reward of the goals that lighting them makes possible
//! later in the epoch (Q-learning over world states).
//!
//! Sections: 1 the configuration, 2 the expert, competence and the selector,
//! 3 one trial, 4 the run's loop over epochs and trials. From the crate it
//! takes only the world (arm, spheres, touch: `grail::world`), the scenario
//! file with its defaults (`grail::experiment::config`, with the enum types of
//! its fields) and the seeding scheme of named random streams (`grail::rng`).
//!
//! It writes `trials.csv`, byte for byte the one `grail run --selector m-grail`
//! writes with the paper's settings (`--preset paper`) for the same scenario, seed and
//! trials: the same arithmetic in the same order, the same draws from the same
//! streams (tests/cli.rs checks every shipped scenario). `grail run` also
//! evaluates the experts now and then; that runs in a world of its own, with no
//! noise and no learning, so it changes nothing here and is left out.

use anyhow::{Context as _, bail};
use clap::Parser;
// The enum types of the configuration's fields (checked in `Hyper::of`).
use grail::agent::competence::{Measure, Prior};
use grail::agent::selector::{SelectorKind, Standstill, Temperature};
use grail::experiment::config::{Experiment, Preset, RunChoice};
use grail::rng::{Rng, stream};
use grail::world::World;
use grail::world::robot::{ACTIVE_JOINTS, Joints};
use nalgebra::{DMatrix, DVector};
use rand::Rng as _;
use rand_distr::{Distribution, StandardNormal};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::PathBuf;

// ==== 1. Configuration =====================================================

#[derive(Parser)]
struct Args {
    /// Scenario file, or the name of a shipped one.
    #[arg(long, default_value = "interdependent")]
    scenario: PathBuf,
    /// Seed of every random stream.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Trials to run (default: the scenario's `protocol.trials`).
    #[arg(long)]
    trials: Option<usize>,
    /// Folder to write `trials.csv` into.
    #[arg(long, default_value = "runs/one-file")]
    out: PathBuf,
    /// More overrides, applied after the paper preset: --set protocol.max_steps=40.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

/// Every hyperparameter, read from the resolved scenario file.
struct Hyper {
    // The protocol.
    trials: usize,
    /// Trials per epoch: the spheres go off (and contexts are redrawn) between epochs.
    trials_per_epoch: usize,
    /// Control steps a trial may last.
    max_steps: usize,
    /// End a trial, learning nothing from that step, when the hand touches
    /// the goal's sphere and it does not light.
    end_at_unlit_touch: bool,
    // The expert.
    /// Radial basis centres per joint (the grid has this to the 4th) and their width.
    centres: usize,
    width: f64,
    critic_rate: f64,
    actor_rate: f64,
    /// The expert's discount per control step.
    expert_gamma: f64,
    /// Ornstein–Uhlenbeck exploration: n ← decay · n + scale · ε.
    noise_decay: f64,
    noise_scale: f64,
    // Competence.
    /// Rate of the competence moving average.
    beta: f64,
    // The selector.
    /// Learning rate and discount (from one trial to the next) of Q.
    alpha: f64,
    gamma: f64,
    /// Softmax temperature, and the probability of a uniform choice instead.
    tau: f64,
    epsilon: f64,
}

impl Hyper {
    /// Read from `x`, refusing settings of the crate beyond the paper's plain
    /// version (which `grail run` has and this file does not).
    fn of(x: &Experiment) -> anyhow::Result<Hyper> {
        let (p, e, c, s) = (
            &x.file.protocol,
            &x.file.expert,
            &x.file.competence,
            &x.file.selector,
        );
        let beyond = [
            ("competence.absolute", c.absolute),
            ("competence.prior", c.prior != Prior::Zero),
            ("competence.progress", c.progress != Measure::Step),
            ("selector.temperature", s.temperature != Temperature::Fixed),
            ("selector.standstill", s.standstill != Standstill::Bootstrap),
            ("selector.novelty", s.novelty != 0.0),
            ("selector.planning", s.planning != 0),
            ("expert.replay", e.replay != 0),
        ];
        if let Some((key, _)) = beyond.iter().find(|(_, off)| *off) {
            bail!(
                "{key}: this file has the paper's plain M-GRAIL only (leave {key} as the paper preset sets it)"
            );
        }
        Ok(Hyper {
            trials: p.trials,
            trials_per_epoch: p.trials_per_epoch,
            max_steps: p.max_steps,
            end_at_unlit_touch: p.end_at_unlit_touch,
            centres: e.centres_per_joint,
            width: e.width,
            critic_rate: e.critic_rate,
            actor_rate: e.actor_rate,
            expert_gamma: e.gamma,
            noise_decay: e.noise_decay,
            noise_scale: e.noise_scale,
            beta: c.beta,
            alpha: s.alpha,
            gamma: s.gamma,
            tau: s.tau,
            epsilon: s.epsilon,
        })
    }
}

// ==== 2. The parts: expert, competence, selector ===========================

// 2a. The expert's features: a normalised Gaussian grid over the 4 joint
// angles (proprioception, scaled to [0, 1]). The expert never sees where its
// sphere is; it learns that from reward alone.

struct Grid {
    n: usize,
    /// 1 / 2σ², σ = width · the spacing 1 / (n − 1) of the centres.
    inv_two_sigma2: f64,
}

impl Grid {
    fn new(n: usize, width: f64) -> Grid {
        let sigma = width * (1.0 / (n - 1) as f64);
        Grid {
            n,
            inv_two_sigma2: 1.0 / (2.0 * sigma * sigma),
        }
    }

    /// φ(s), n⁴ features summing to 1. The Gaussians are separable, so is the
    /// normalisation: g_j(k) = exp(−(s_j − k/(n−1))² / 2σ²) / Σ_k' (the same),
    /// and φ(k₁, k₂, k₃, k₄) = g₁(k₁) g₂(k₂) g₃(k₃) g₄(k₄), row-major.
    fn features(&self, s: &Joints) -> DVector<f64> {
        let n = self.n;
        let g: Vec<Vec<f64>> = s
            .iter()
            .map(|&x| {
                let raw: Vec<f64> = (0..n)
                    .map(|k| {
                        let d = x - k as f64 / (n - 1) as f64;
                        (-d * d * self.inv_two_sigma2).exp()
                    })
                    .collect();
                let sum: f64 = raw.iter().sum();
                raw.iter().map(|v| v / sum).collect()
            })
            .collect();
        let mut phi = Vec::with_capacity(n.pow(ACTIVE_JOINTS as u32));
        for a in &g[0] {
            for b in &g[1] {
                let ab = a * b;
                for c in &g[2] {
                    let abc = ab * c;
                    phi.extend(g[3].iter().map(|d| abc * d));
                }
            }
        }
        DVector::from_vec(phi)
    }
}

// 2b. The expert: CACLA (Van Hasselt & Wiering, 2007), a linear critic
// V(s) = v · φ(s) and a linear actor μ(s) = W φ(s) over joint velocities,
// learning online from every step (no replay).

struct Expert {
    /// W, ACTIVE_JOINTS × n⁴.
    actor: DMatrix<f64>,
    /// v, n⁴.
    critic: DVector<f64>,
    /// The exploration noise, restarted at 0 every trial.
    noise: [f64; ACTIVE_JOINTS],
    /// The mean and the action of the last `act`, for `learn`.
    mean: DVector<f64>,
    action: [f64; ACTIVE_JOINTS],
    /// The expert's own random stream (`expert/<goal>`).
    rng: Rng,
}

impl Expert {
    fn new(features: usize, rng: Rng) -> Expert {
        Expert {
            actor: DMatrix::zeros(ACTIVE_JOINTS, features),
            critic: DVector::zeros(features),
            noise: [0.0; ACTIVE_JOINTS],
            mean: DVector::zeros(ACTIVE_JOINTS),
            action: [0.0; ACTIVE_JOINTS],
            rng,
        }
    }

    /// μ = W φ(s); n_j ← decay · n_j + scale · ε_j, ε_j ~ N(0, 1);
    /// a_j = clip(clip(μ_j) + n_j) in [−1, 1] (times the maximum joint speed).
    fn act(&mut self, h: &Hyper, phi: &DVector<f64>) -> [f64; ACTIVE_JOINTS] {
        self.mean.gemv(1.0, &self.actor, phi, 0.0);
        for j in 0..ACTIVE_JOINTS {
            let mu = self.mean[j].clamp(-1.0, 1.0);
            let eps: f64 = StandardNormal.sample(&mut self.rng);
            self.noise[j] = h.noise_decay * self.noise[j] + h.noise_scale * eps;
            self.action[j] = (mu + self.noise[j]).clamp(-1.0, 1.0);
        }
        self.action
    }

    /// The last action's outcome: reward r, and the features of where it led
    /// (`None` after a success: no bootstrap).
    fn learn(&mut self, h: &Hyper, phi: &DVector<f64>, next: Option<&DVector<f64>>, r: f64) {
        // δ = r + γ V(s') − V(s)
        let v = self.critic.dot(phi);
        let target = match next {
            None => r,
            Some(next) => r + h.expert_gamma * self.critic.dot(next),
        };
        let delta = target - v;
        // v += α_c δ φ(s)
        self.critic.axpy(h.critic_rate * delta, phi, 1.0);
        // The action did better than expected: W += α_a (a − μ) φ(s)ᵀ.
        if delta > 0.0 {
            let diff = DVector::from_fn(ACTIVE_JOINTS, |j, _| self.action[j] - self.mean[j]);
            self.actor.ger(h.actor_rate, &diff, phi, 1.0);
        }
    }
}

// 2c. Competence and intrinsic reward, per (state, goal), the state being the
// bit pattern of context features and spheres at the trial's start.

/// C[s][g], an exponential moving average of outcomes; 0 where never
/// measured (the zero prior).
struct Competence {
    c: HashMap<(u64, usize), f64>,
}

impl Competence {
    /// C[s][g] += β (outcome − C[s][g]); returns (C_before, C_after). The
    /// intrinsic reward is the signed step im = C_after − C_before.
    fn update(&mut self, h: &Hyper, s: u64, g: usize, success: bool) -> (f64, f64) {
        let outcome = if success { 1.0 } else { 0.0 };
        let c = self.c.entry((s, g)).or_insert(0.0);
        let before = *c;
        *c = before + h.beta * (outcome - before);
        (before, *c)
    }
}

// 2d. M-GRAIL's values and choice.

struct Selector {
    /// Q[s][g], 0 where never learned.
    q: HashMap<u64, Vec<f64>>,
    goals: usize,
    /// The selector's own random stream (`selector`).
    rng: Rng,
}

impl Selector {
    fn values(&self, s: u64) -> Vec<f64> {
        self.q
            .get(&s)
            .map_or_else(|| vec![0.0; self.goals], Vec::clone)
    }

    /// With probability ε a uniform goal, else one drawn from the softmax
    /// P(g) = exp((Q[s][g] − max Q[s]) / τ) / Σ_g' (the same). Always two
    /// draws, whichever branch is taken.
    fn choose(&mut self, h: &Hyper, s: u64) -> usize {
        let q = self.values(s);
        let explore = self.rng.random::<f64>() < h.epsilon;
        let u = self.rng.random::<f64>();
        if explore {
            return ((u * q.len() as f64) as usize).min(q.len() - 1);
        }
        let max = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let w: Vec<f64> = q.iter().map(|v| ((v - max) / h.tau).exp()).collect();
        let sum: f64 = w.iter().sum();
        let mut acc = 0.0;
        for (g, wg) in w.iter().enumerate() {
            acc += wg / sum;
            if u < acc {
                return g;
            }
        }
        q.len() - 1
    }

    /// Q[s][g] += α (im + γ max_g' Q[s'][g'] − Q[s][g]), s' the state the next
    /// trial of the epoch starts from (also when the trial changed nothing and
    /// s' = s); `None` at the epoch's end, which is terminal (no bootstrap).
    fn learn(&mut self, h: &Hyper, s: u64, g: usize, im: f64, next: Option<u64>) {
        let bootstrap = next.map_or(0.0, |n| {
            h.gamma * self.values(n).into_iter().fold(f64::NEG_INFINITY, f64::max)
        });
        let goals = self.goals;
        let q = &mut self.q.entry(s).or_insert_with(|| vec![0.0; goals])[g];
        *q += h.alpha * (im + bootstrap - *q);
    }
}

// ==== 3. One trial ==========================================================

/// The goal's expert drives the arm from home until the goal lights, the step
/// budget runs out or (if asked) the hand touches the goal unlit. Returns
/// (success, steps, achievable: the goal's precondition held before a step).
fn trial(
    h: &Hyper,
    world: &mut World,
    grid: &Grid,
    e: &mut Expert,
    goal: usize,
) -> (bool, usize, bool) {
    e.noise = [0.0; ACTIVE_JOINTS];
    let mut phi = grid.features(&world.proprioception());
    let mut achievable = false;
    for step in 1..=h.max_steps {
        // Touches resolve against the state before the step.
        achievable = achievable || world.precondition_holds(goal);
        let action = e.act(h, &phi);
        let success = world.step(&action).contains(&goal);
        // Reached and not lit: the precondition is missing.
        let unlit = !success && h.end_at_unlit_touch && world.touched()[goal];
        let next = grid.features(&world.proprioception());
        // Reward 1 when the goal lights, else 0.
        if !unlit {
            let r = if success { 1.0 } else { 0.0 };
            e.learn(h, &phi, (!success).then_some(&next), r);
        }
        if success || unlit {
            return (success, step, achievable || success);
        }
        phi = next;
    }
    (false, h.max_steps, achievable)
}

// ==== 4. The run: epochs of trials, each chosen, run, learned from, recorded

const HEADER: &str =
    "trial,epoch,goal,state,success,steps,competence,intrinsic_reward,wasted,shortcut";

fn main() -> std::process::ExitCode {
    match run(Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("one_file: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> anyhow::Result<()> {
    // The scenario with every default filled in, the paper preset under the
    // file's own keys, then --set.
    let x = Experiment::load(
        &args.scenario,
        &RunChoice {
            preset: Some(Preset::Paper),
            selector: Some(SelectorKind::MGrail),
            seed: Some(args.seed),
            trials: args.trials,
            set: args.set,
        },
    )?;
    let h = Hyper::of(&x)?;
    let goals = x.goals();

    // Every part draws from its own stream of the run's seed, named as
    // `grail run` names it, so no part's draws depend on another's.
    let mut world = World::new(x.scenario.clone(), stream(x.seed, "world"));
    let grid = Grid::new(h.centres, h.width);
    let features = h.centres.pow(ACTIVE_JOINTS as u32);
    let mut experts: Vec<Expert> = goals
        .iter()
        .map(|g| Expert::new(features, stream(x.seed, &format!("expert/{g}"))))
        .collect();
    let mut competence = Competence { c: HashMap::new() };
    let mut selector = Selector {
        q: HashMap::new(),
        goals: goals.len(),
        rng: stream(x.seed, "selector"),
    };

    let mut csv = format!("{HEADER}\n");
    for t in 0..h.trials {
        // An epoch opens: every sphere off, the per-epoch contexts drawn again.
        if t % h.trials_per_epoch == 0 {
            world.begin_epoch();
        }
        // A trial opens: the per-trial contexts drawn, the arm at home (+ jitter).
        world.begin_trial();
        let state = world.state();
        let s = state.key();

        // The selector chooses; the goal's expert tries it and learns.
        let goal = selector.choose(&h, s);
        let ready = world.precondition_holds(goal);
        let (success, steps, achievable) = trial(&h, &mut world, &grid, &mut experts[goal], goal);

        // The selector learns: competence's step is the intrinsic reward, and
        // Q bootstraps from the state the trial left, unless the epoch (or the
        // run) ends here.
        let last = (t + 1) % h.trials_per_epoch == 0 || t + 1 == h.trials;
        let next = (!last).then(|| world.state().key());
        let (before, after) = competence.update(&h, s, goal, success);
        let im = after - before;
        selector.learn(&h, s, goal, im, next);

        // The record: wasted if the goal could not light at any step; a
        // shortcut if it lit though its precondition was false at the start.
        writeln!(
            csv,
            "{},{},{},{},{},{},{after:.6},{im:.6},{},{}",
            t + 1,
            t / h.trials_per_epoch + 1,
            goals[goal],
            state.label(),
            u8::from(success),
            steps,
            u8::from(!achievable),
            u8::from(success && !ready),
        )?;
    }
    let path = args.out.join("trials.csv");
    std::fs::create_dir_all(&args.out)
        .and_then(|()| std::fs::write(&path, csv))
        .with_context(|| format!("cannot write {}", path.display()))?;
    let (n, name, seed, path) = (h.trials, &x.file.name, x.seed, path.display());
    println!("{n} trials of {name}, plain M-GRAIL, seed {seed}: {path}");
    Ok(())
}
