//! Op counts: the renderer's own counters over the 36-frame turntable of
//! every scene in every mode, next to the floor, with the checks CI runs.
//!
//! `cargo bench --bench ops` prints the op-count tables and exits non-zero
//! if, on any frame, adaptive or cutoff evaluates more specular terms than
//! blinn or fewer than the floor, tests more pixels than blinn evaluates, or
//! blinn's audit finds a significant term in a triangle the exact classifier
//! calls Lambert. The paper's edges-only mode evaluating fewer than the floor
//! is recorded, not failed: that is the bug it is kept to show.
//!
//! `cargo bench --bench ops -- --report FILE` also reads the instruction
//! counts (`benches/instructions.rs`) and times (`benches/time.rs`) of the
//! last run from the target directory and writes the whole `BENCHMARKS.md`
//! to `FILE` (and with `--readme README.md` the README's benchmark section,
//! between its markers); `benches/run.sh` runs all three first.

use std::process::ExitCode;

use glisten::{ShadingMode, Stats};
use glisten_tests::scene::check_stats;

mod report;
mod scenes;

use scenes::{BAND_ROWS, Case, FRAMES, Fixture};

/// The counters of one scene, summed over the turntable, per mode.
#[derive(Clone, Debug)]
pub struct Row {
    /// The scene.
    pub case: Case,
    /// The scene's name.
    pub name: String,
    /// Triangles in the mesh.
    pub triangles: u32,
    /// Sums over the frames, in the order of `ShadingMode::ALL`.
    pub totals: [Stats; 5],
}

impl Row {
    /// The totals of `mode`.
    pub fn of(&self, mode: ShadingMode) -> &Stats {
        let i = ShadingMode::ALL.iter().position(|&m| m == mode);
        &self.totals[i.unwrap_or(0)]
    }

    /// The floor: blinn's significant (pixel, light) pairs.
    pub fn floor(&self) -> u32 {
        self.of(ShadingMode::Blinn)
            .specular_significant
            .unwrap_or(0)
    }
}

/// Renders every frame of `case` in every mode; returns the row and, in
/// `failures`, every frame that breaks a bound.
fn measure(case: Case, failures: &mut Vec<String>) -> Option<Row> {
    let mut r = Fixture::new(case, BAND_ROWS)?;
    let name = case.model.name();
    let lights = case.lights.count();
    let mut totals = [Stats::default(); 5];
    for frame in 0..FRAMES as usize {
        let stats = ShadingMode::ALL.map(|mode| {
            let s = r.frame(frame, mode, mode == ShadingMode::Blinn);
            check_stats(&s, lights);
            s
        });
        let [blinn, _, cutoff, adaptive, _] = stats;
        let floor = blinn.specular_significant.unwrap_or(0);
        let at = |what: &str| format!("{name} n={} frame {frame}: {what}", case.shininess);
        if blinn.specular_missed != Some(0) {
            failures.push(at(&format!(
                "blinn's audit found {:?} significant terms in triangles classed Lambert",
                blinn.specular_missed
            )));
        }
        for (mode, s) in [("cutoff", cutoff), ("adaptive", adaptive)] {
            if s.specular_evaluated < floor || s.specular_evaluated > blinn.specular_evaluated {
                failures.push(at(&format!(
                    "{mode} evaluated {} specular terms, outside [floor {floor}, blinn {}]",
                    s.specular_evaluated, blinn.specular_evaluated
                )));
            }
            if s.specular_tested > blinn.specular_evaluated {
                failures.push(at(&format!(
                    "{mode} tested {} pixels, more than blinn's {}",
                    s.specular_tested, blinn.specular_evaluated
                )));
            }
        }
        for (t, s) in totals.iter_mut().zip(stats) {
            *t += s;
        }
    }
    Some(Row {
        case,
        name,
        triangles: r.mesh.triangles.len() as u32,
        totals,
    })
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str| {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let (report, readme) = (value("--report"), value("--readme"));
    let mut failures = Vec::new();
    let rows: Vec<Row> = Case::all()
        .into_iter()
        .filter_map(|case| measure(case, &mut failures))
        .collect();
    println!("{}", report::op_tables(&rows));
    for f in &failures {
        eprintln!("FAILED: {f}");
    }
    if let Some(path) = report {
        match report::write(&path, readme.as_deref(), &rows, &failures) {
            Ok(()) => eprintln!("wrote {path}"),
            Err(e) => {
                eprintln!("cannot write {path}: {e}");
                return ExitCode::FAILURE;
            }
        }
    }
    if failures.is_empty() {
        println!(
            "op-count check: {} scenes x {FRAMES} frames x 5 modes, all within [floor, blinn]",
            rows.len()
        );
        ExitCode::SUCCESS
    } else {
        eprintln!("op-count check: {} failures", failures.len());
        ExitCode::FAILURE
    }
}
