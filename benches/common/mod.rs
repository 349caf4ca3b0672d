//! The benchmark scene: the dam break of `assets/scenarios/dam_break_bench.ron` (a 1 m × 2 m
//! water column in a 4 m × 3 m tank with three layers of free-slip wall particles,
//! continuity density, cubic spline, h = 1.3 dx, α = 0.02, β = 0, μ = 0) at any spacing.

use glam::DVec2;
use terrasph::engine::walls::geometry::{fluid_sides, wall_particles_with_normals};
use terrasph::engine::{MaterialSpec, ParticleWallSpec, Scene, WaterSpec};

/// Water column width and height [m].
pub const COLUMN: (f64, f64) = (1.0, 2.0);
/// Wall layers.
pub const LAYERS: u32 = 3;

/// Spacing that gives about `n` water particles in the column.
pub fn dx_for(n: usize) -> f64 {
    (COLUMN.0 * COLUMN.1 / n as f64).sqrt()
}

/// The dam-break scene at spacing `dx` (dx = 0.01 m gives 20 000 water particles).
pub fn dam_break(dx: f64) -> Scene<DVec2> {
    let mut scene = Scene::<DVec2>::new("dam_break_bench", dx);
    // Scene::new already sets cubic spline, h = 1.3 dx, continuity, g = 9.81, CFL 0.25.
    let water = scene.add_material(
        "water",
        MaterialSpec::Water(WaterSpec {
            density: 1000.0,
            viscosity: 0.0,
            alpha: 0.02,
            beta: 0.0,
            ..WaterSpec::default()
        }),
    );
    scene.add_box(water, DVec2::ZERO, DVec2::new(COLUMN.0, COLUMN.1), DVec2::ZERO, true);
    let tank = [DVec2::new(0.0, 3.0), DVec2::new(0.0, 0.0), DVec2::new(4.0, 0.0), DVec2::new(4.0, 3.0)];
    let body: Vec<DVec2> = scene.particles.iter().map(|p| p.x).collect();
    let sides = fluid_sides(&tank, &body, (LAYERS as f64 + 2.0) * dx);
    // As `from_scenario` lays a `Particles` wall (the normals only matter for no-slip walls).
    let laid = wall_particles_with_normals(&tank, &sides, dx, LAYERS);
    scene.particle_walls.push(ParticleWallSpec {
        name: "tank".into(),
        points: laid.iter().map(|p| p.0).collect(),
        normals: laid.iter().map(|p| (p.1, p.2)).collect(),
        friction_angle: None, // the friction cap is for soil contact only
        no_slip: false,
    });
    scene
}

/// A rayon pool of `n` threads.
pub fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("rayon pool")
}

/// CPU ticks (busy ticks of the whole machine, all ticks, ticks of this process), from
/// /proc/stat and /proc/self/stat; zeros where unavailable.
pub fn cpu_ticks() -> (u64, u64, u64) {
    let stat = std::fs::read_to_string("/proc/stat").unwrap_or_default();
    let f: Vec<u64> =
        stat.lines().next().unwrap_or("").split_whitespace().skip(1).filter_map(|v| v.parse().ok()).collect();
    let total: u64 = f.iter().take(8).sum();
    let idle = f.get(3).copied().unwrap_or(0) + f.get(4).copied().unwrap_or(0);
    let me = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // After the command name (in parentheses) come state, ppid, …: utime is the 12th field
    // from there, stime the 13th (proc(5): fields 14 and 15).
    let rest: Vec<&str> = me.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let field = |k: usize| rest.get(k).and_then(|v| v.parse::<u64>().ok()).unwrap_or(0);
    (total.saturating_sub(idle), total, field(11) + field(12))
}

/// Share of the machine's CPU time that other processes used between two [`cpu_ticks`].
pub fn others_share(a: (u64, u64, u64), b: (u64, u64, u64)) -> f64 {
    let busy = b.0.saturating_sub(a.0) as f64;
    let total = b.1.saturating_sub(a.1).max(1) as f64;
    let mine = b.2.saturating_sub(a.2) as f64;
    ((busy - mine) / total).max(0.0)
}

/// Measurement gate for a shared machine: a timed run during which other processes took more
/// than `threshold` of the CPU is waited out and redone (other load only ever slows a run
/// down, so the fastest try is kept when every try was disturbed).
#[derive(Debug)]
pub struct Gate {
    /// Largest share of the CPU other processes may take during a kept run.
    pub threshold: f64,
    /// Tries per run.
    pub tries: u32,
    /// Total time the gate may spend waiting for quiet and in discarded runs; after that it
    /// only measures.
    pub wait_budget: std::time::Duration,
    /// Time spent waiting and in discarded runs so far.
    pub waited: std::time::Duration,
    /// Runs kept undisturbed.
    pub clean: u64,
    /// Runs redone.
    pub redone: u64,
    /// Runs kept although disturbed (all tries disturbed, or no budget left).
    pub disturbed: u64,
    /// Largest others' share among the disturbed runs kept.
    pub worst: f64,
}

impl Gate {
    /// A gate with a 5 % threshold, 4 tries a run, `wait_budget` of waiting in total.
    pub fn new(wait_budget: std::time::Duration) -> Gate {
        Gate {
            threshold: 0.05,
            tries: 4,
            wait_budget,
            waited: std::time::Duration::ZERO,
            clean: 0,
            redone: 0,
            disturbed: 0,
            worst: 0.0,
        }
    }

    /// Wait (in 0.25 s windows, within the budget) until other processes are quiet.
    pub fn wait_quiet(&mut self) {
        while self.waited < self.wait_budget {
            let a = cpu_ticks();
            let t = std::time::Instant::now();
            std::thread::sleep(std::time::Duration::from_millis(250));
            self.waited += t.elapsed();
            if others_share(a, cpu_ticks()) <= self.threshold {
                return;
            }
        }
    }

    /// Time `run`, redoing it while other processes disturb it (see [`Gate`]).
    pub fn measure(&mut self, mut run: impl FnMut()) -> std::time::Duration {
        let mut best = std::time::Duration::MAX;
        let mut best_share = 0.0;
        for k in 0..self.tries {
            let a = cpu_ticks();
            let t = std::time::Instant::now();
            run();
            let d = t.elapsed();
            let share = others_share(a, cpu_ticks());
            if share <= self.threshold {
                self.clean += 1;
                return d;
            }
            self.waited += d; // a discarded run counts against the budget too
            if d < best {
                (best, best_share) = (d, share);
            }
            if k + 1 == self.tries || self.waited >= self.wait_budget {
                break;
            }
            self.redone += 1;
            self.wait_quiet();
        }
        self.disturbed += 1;
        self.worst = self.worst.max(best_share);
        best
    }

    /// One line of counts.
    pub fn summary(&self) -> String {
        format!(
            "{} clean, {} redone, {} kept disturbed (others up to {:.0} %), waited {:.1} s",
            self.clean,
            self.redone,
            self.disturbed,
            100.0 * self.worst,
            self.waited.as_secs_f64()
        )
    }
}
