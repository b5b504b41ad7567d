//! Writes `BENCHMARKS.md`: the op-count tables from this run of `ops`, the
//! instruction counts from gungraun's `summary.json` files and the times
//! from criterion's `estimates.json` files of the last runs of
//! `instructions` and `time` (which `benches/run.sh` runs just before), the
//! headline numbers, and where the run came from.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use glisten::ShadingMode;
use serde_json::Value;

use crate::Row;
use crate::scenes::{self, BAND_ROWS, Case, FRAMES, Lights, SHININESS, SIZE};

/// Modes within the 1-LSB budget (lambert and paper are not).
const EXACT_MODES: [ShadingMode; 3] = [
    ShadingMode::Blinn,
    ShadingMode::Cutoff,
    ShadingMode::Adaptive,
];

/// `x` with thousands separators.
fn int(x: f64) -> String {
    let digits = format!("{:.0}", x.abs());
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    if x < -0.5 { format!("-{out}") } else { out }
}

/// `a / b` to three decimals, or a dash.
fn ratio(a: f64, b: f64) -> String {
    if b > 0.0 {
        format!("{:.3}", a / b)
    } else {
        "-".into()
    }
}

/// Per-frame mean of a turntable total.
fn per_frame(total: u32) -> f64 {
    f64::from(total) / f64::from(FRAMES)
}

fn lights_label(case: &Case) -> &'static str {
    match case.lights {
        Lights::One => "1",
        Lights::Three => "3",
        Lights::FaceCentre => "1, H through a face",
    }
}

/// The op-count tables (section 1 of the report).
pub fn op_tables(rows: &[Row]) -> String {
    use ShadingMode::{Adaptive, Blinn, Cutoff, Paper};
    let mut s = String::new();
    s.push_str(
        "### 1a. Specular evaluations per frame ((pixel, light) pairs whose `pow` ran)\n\n\
         | scene | n | lights | pixels shaded | floor | blinn | cutoff | adaptive | paper | adaptive / blinn | adaptive / floor | paper / floor |\n\
         |---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n",
    );
    for r in rows {
        let ev = |m| f64::from(r.of(m).specular_evaluated);
        let floor = f64::from(r.floor());
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.name,
            r.case.shininess,
            lights_label(&r.case),
            int(per_frame(r.of(Blinn).pixels_shaded)),
            int(floor / f64::from(FRAMES)),
            int(ev(Blinn) / f64::from(FRAMES)),
            int(ev(Cutoff) / f64::from(FRAMES)),
            int(ev(Adaptive) / f64::from(FRAMES)),
            int(ev(Paper) / f64::from(FRAMES)),
            ratio(ev(Adaptive), ev(Blinn)),
            ratio(ev(Adaptive), floor),
            ratio(ev(Paper), floor),
        );
    }
    s.push_str(
        "\n### 1b. Per-pixel cosine tests and triangle classes per frame\n\n\
         | scene | n | lights | triangles | rasterized | pixels / triangle | adaptive: Blinn | adaptive: Lambert | f_L | 9 / f_L | paper: Blinn | cutoff tested | adaptive tested | adaptive tested / blinn |\n\
         |---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n",
    );
    for r in rows {
        let a = r.of(Adaptive);
        let raster = f64::from(a.triangles_rasterized);
        let f_l = f64::from(a.triangles_lambert) / raster.max(1.0);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.1} | {} | {} | {:.2} | {} | {} | {} | {} | {} |",
            r.name,
            r.case.shininess,
            lights_label(&r.case),
            int(f64::from(r.triangles)),
            int(raster / f64::from(FRAMES)),
            f64::from(a.pixels_shaded) / raster.max(1.0),
            int(per_frame(a.triangles_blinn)),
            int(per_frame(a.triangles_lambert)),
            f_l,
            if f_l > 0.0 {
                format!("{:.0}", 9.0 / f_l)
            } else {
                "-".into()
            },
            int(per_frame(r.of(Paper).triangles_blinn)),
            int(per_frame(r.of(Cutoff).specular_tested)),
            int(per_frame(a.specular_tested)),
            ratio(
                f64::from(a.specular_tested),
                f64::from(r.of(Blinn).specular_evaluated)
            ),
        );
    }
    s
}

/// Instruction counts per turntable, by mode and row of
/// `Case::instruction_rows`, and the classifier's counts by benchmark.
#[derive(Debug, Default)]
struct Instructions {
    /// `frames[row][mode]`, in the order of `ShadingMode::ALL`.
    frames: Vec<[Option<u64>; 5]>,
    /// `(function, id)` -> instructions.
    classifier: Vec<(String, String, u64)>,
}

impl Instructions {
    fn classifier(&self, function: &str, id: &str) -> Option<u64> {
        self.classifier
            .iter()
            .find(|(f, i, _)| f == function && i == id)
            .map(|c| c.2)
    }
}

/// Every `summary.json` under `dir`.
fn summaries(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            summaries(&p, out);
        } else if p.file_name().is_some_and(|n| n == "summary.json") {
            out.push(p);
        }
    }
}

/// Callgrind's total instructions (`Ir`) in a gungraun summary.
fn total_ir(v: &Value) -> Option<u64> {
    v["profiles"]
        .as_array()?
        .iter()
        .find_map(|p| p["data"]["total"]["metrics"]["Ir"]["values"]["new"].as_u64())
}

fn read_instructions(target: &Path) -> Instructions {
    let mut files = Vec::new();
    summaries(
        &target.join("gungraun/glisten-tests/instructions"),
        &mut files,
    );
    let mut out = Instructions {
        frames: vec![[None; 5]; Case::instruction_rows().len()],
        ..Default::default()
    };
    for f in files {
        let Some(v) = std::fs::read_to_string(&f)
            .ok()
            .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        else {
            continue;
        };
        let (Some(function), Some(id), Some(ir)) =
            (v["function_name"].as_str(), v["id"].as_str(), total_ir(&v))
        else {
            continue;
        };
        let mode = ShadingMode::from_name(function)
            .and_then(|m| ShadingMode::ALL.iter().position(|&x| x == m));
        let row = id
            .strip_prefix("row_")
            .and_then(|r| r.parse::<usize>().ok());
        match (mode, row) {
            (Some(m), Some(r)) if r < out.frames.len() => out.frames[r][m] = Some(ir),
            _ => out.classifier.push((function.into(), id.into(), ir)),
        }
    }
    out
}

/// A criterion estimate: the median and its 95% confidence interval, ns per
/// iteration (one turntable), of the pass with the smallest median, and
/// the largest median of the other passes.
#[derive(Clone, Copy, Debug)]
struct Estimate {
    median: f64,
    lower: f64,
    upper: f64,
    worst_pass: f64,
    passes: usize,
}

/// The median estimate in one criterion `estimates.json`.
fn read_median(path: &Path) -> Option<(f64, f64, f64)> {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    let m = &v["median"];
    Some((
        m["point_estimate"].as_f64()?,
        m["confidence_interval"]["lower_bound"].as_f64()?,
        m["confidence_interval"]["upper_bound"].as_f64()?,
    ))
}

/// The estimate of benchmark `id` over the passes `benches/run.sh` saved
/// as criterion baselines `pass1`, `pass2`, ... (or criterion's `new` for
/// a plain `cargo bench --bench time`).
fn read_estimate(target: &Path, id: &str) -> Option<Estimate> {
    let dir = target.join("criterion").join(scenes::TIME_GROUP).join(id);
    let mut medians: Vec<(f64, f64, f64)> = std::fs::read_dir(&dir)
        .ok()?
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("pass"))
        .filter_map(|e| read_median(&e.path().join("estimates.json")))
        .collect();
    if medians.is_empty() {
        medians.extend(read_median(&dir.join("new/estimates.json")));
    }
    let best = *medians.iter().min_by(|a, b| a.0.total_cmp(&b.0))?;
    let worst = medians.iter().map(|m| m.0).fold(best.0, f64::max);
    Some(Estimate {
        median: best.0,
        lower: best.1,
        upper: best.2,
        worst_pass: worst,
        passes: medians.len(),
    })
}

/// The first line a command prints, or `unknown`.
fn command_line(program: &str, args: &[&str]) -> String {
    Command::new(program)
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .next()
                .map(str::to_string)
        })
        .unwrap_or_else(|| "unknown".into())
}

/// The machine and build the numbers come from.
fn provenance() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|c| {
            c.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let commit = command_line("git", &["rev-parse", "HEAD"]);
    let dirty = command_line(
        "git",
        &[
            "status",
            "--porcelain",
            "--untracked-files=no",
            "--",
            ".",
            ":!BENCHMARKS.md",
        ],
    );
    let tree = if dirty == "unknown" {
        "clean tree"
    } else {
        "with uncommitted changes"
    };
    let elapsed = std::env::var("BENCH_STARTED")
        .ok()
        .and_then(|s| s.parse::<u64>().ok())
        .and_then(|t0| {
            let now = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .ok()?
                .as_secs();
            Some(format!("{} min {} s", (now - t0) / 60, (now - t0) % 60))
        })
        .unwrap_or_else(|| "not measured (run without benches/run.sh)".into());
    format!(
        "- Command: `bash benches/run.sh` (build, the three benchmarks, this file)\n\
         - Commit: `{commit}` ({tree})\n\
         - Date: {}\n\
         - Machine: {cpu}, {} logical cores (`nproc`), {}\n\
         - Toolchain: {}; {}; {} (gungraun's runner)\n\
         - Run time of the command: {elapsed}\n\
         - Load average (1, 5, 15 min; {} cores): {} at the start, {} at the end\n",
        command_line("date", &["-u", "+%Y-%m-%d %H:%M UTC"]),
        command_line("nproc", &[]),
        command_line("uname", &["-sr"]),
        command_line("rustc", &["-V"]),
        command_line("valgrind", &["--version"]),
        command_line("gungraun-runner", &["--version"]),
        command_line("nproc", &[]),
        std::env::var("BENCH_LOAD").unwrap_or_else(|_| "unknown".into()),
        std::fs::read_to_string("/proc/loadavg")
            .map(|l| l.split(' ').take(3).collect::<Vec<_>>().join(" "))
            .unwrap_or_else(|_| "unknown".into()),
    )
}

/// The op-count row of an instruction row's scene.
fn row_of<'r>(rows: &'r [Row], case: &Case) -> Option<&'r Row> {
    rows.iter().find(|r| r.case == *case)
}

/// Adaptive against the cheapest other mode within the budget on one row
/// of table 2a.
struct Contest {
    /// Scene, n and lights.
    label: String,
    /// The row is the headline scene.
    headline: bool,
    /// The cheapest mode within the budget.
    fewest: ShadingMode,
    /// Its instructions / adaptive's.
    ratio: f64,
    /// Pixels shaded per rasterized triangle.
    pixels_per_triangle: f64,
    /// Share of rasterized triangles classed Lambert.
    f_l: f64,
    /// Per-pixel tests adaptive saves against cutoff, per rasterized
    /// (triangle, light) it classifies.
    saved_per_class: f64,
}

/// Section 2 and the facts the closing note needs.
struct InstructionSection {
    text: String,
    /// Instructions per frame by mode on the headline scene.
    headline: Option<[f64; 5]>,
    /// Rows where adaptive is the cheapest mode within the budget.
    wins: Vec<Contest>,
    /// Rows where another mode within the budget is.
    losses: Vec<Contest>,
}

fn instruction_section(rows: &[Row], ins: &Instructions) -> InstructionSection {
    use ShadingMode::{Adaptive, Blinn, Cutoff, Lambert};
    let mut t = String::new();
    let mut px = String::new();
    let mut headline = None;
    let mut losses = Vec::new();
    let mut wins = Vec::new();
    t.push_str(
        "### 2a. Instructions per frame (mean over the turntable)\n\n\
         | scene | n | lights | blinn | lambert | cutoff | adaptive | paper | adaptive / blinn | cutoff / blinn | adaptive / lambert | adaptive / cutoff | fewest within budget |\n\
         |---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|---|\n",
    );
    px.push_str(
        "### 2b. Instructions per shaded pixel (frame instructions / pixels shaded)\n\n\
         | scene | n | lights | pixels shaded | blinn | lambert | cutoff | adaptive | paper |\n\
         |---|--:|--:|--:|--:|--:|--:|--:|--:|\n",
    );
    for (i, case) in Case::instruction_rows().iter().enumerate() {
        let (Some(row), Some(counts)) = (row_of(rows, case), ins.frames.get(i)) else {
            continue;
        };
        if counts.iter().any(Option::is_none) {
            continue;
        }
        let get = |m: ShadingMode| {
            let k = ShadingMode::ALL.iter().position(|&x| x == m).unwrap_or(0);
            counts[k].unwrap_or(0) as f64 / f64::from(FRAMES)
        };
        let fewest = EXACT_MODES
            .into_iter()
            .min_by(|&a, &b| get(a).total_cmp(&get(b)))
            .unwrap_or(Adaptive);
        let per_mode: Vec<String> = ShadingMode::ALL.iter().map(|&m| int(get(m))).collect();
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            row.name,
            case.shininess,
            lights_label(case),
            per_mode.join(" | "),
            ratio(get(Adaptive), get(Blinn)),
            ratio(get(Cutoff), get(Blinn)),
            ratio(get(Adaptive), get(Lambert)),
            ratio(get(Adaptive), get(Cutoff)),
            fewest.name(),
        );
        let pixels = per_frame(row.of(Blinn).pixels_shaded);
        let per_px: Vec<String> = ShadingMode::ALL
            .iter()
            .map(|&m| format!("{:.0}", get(m) / pixels.max(1.0)))
            .collect();
        let _ = writeln!(
            px,
            "| {} | {} | {} | {} | {} |",
            row.name,
            case.shininess,
            lights_label(case),
            int(pixels),
            per_px.join(" | ")
        );
        let label = format!(
            "{} (n = {}, {} light{})",
            row.name,
            case.shininess,
            lights_label(case),
            if case.lights == Lights::Three {
                "s"
            } else {
                ""
            }
        );
        if *case == Case::HEADLINE {
            headline = Some(ShadingMode::ALL.map(get));
        }
        let a = row.of(Adaptive);
        let raster = f64::from(a.triangles_rasterized).max(1.0);
        let runner_up = EXACT_MODES
            .into_iter()
            .filter(|&m| m != Adaptive)
            .min_by(|&x, &y| get(x).total_cmp(&get(y)))
            .unwrap_or(Cutoff);
        let other = if fewest == Adaptive {
            runner_up
        } else {
            fewest
        };
        let contest = Contest {
            label,
            headline: *case == Case::HEADLINE,
            fewest,
            ratio: get(other) / get(Adaptive),
            pixels_per_triangle: f64::from(a.pixels_shaded) / raster,
            f_l: f64::from(a.triangles_lambert) / raster,
            saved_per_class: f64::from(row.of(Cutoff).specular_tested - a.specular_tested)
                / (raster * f64::from(case.lights.count())),
        };
        if fewest == Adaptive {
            wins.push(contest);
        } else {
            losses.push(contest);
        }
    }
    let mut text = t;
    text.push('\n');
    text.push_str(&px);
    text.push('\n');
    text.push_str(&classifier_table(rows, ins));
    InstructionSection {
        text,
        headline,
        wins,
        losses,
    }
}

/// Section 2c: the classifier alone.
fn classifier_table(rows: &[Row], ins: &Instructions) -> String {
    let teapot = row_of(rows, &Case::HEADLINE).map_or(1, |r| r.triangles.max(1));
    let teapot = f64::from(teapot);
    let pairs = teapot * f64::from(FRAMES);
    let mut s = format!(
        "### 2c. The per-triangle classifier alone (teapot: {} triangles x {FRAMES} frames' half vectors)\n\n\
         Instructions per (triangle, light), net of the bare loop over the same pairs \
         (`classify_loop`, given in its own column). `TriangleNormals::new` is the per-triangle \
         part all lights share.\n\n\
         | n | loop (per pair) | exact test | edges-only test (paper) | `TriangleNormals::new` |\n\
         |--:|--:|--:|--:|--:|\n",
        int(teapot)
    );
    for (k, n) in SHININESS.iter().enumerate() {
        let id = format!("n_{k}");
        let Some(base) = ins.classifier("classify_loop", &id) else {
            continue;
        };
        let net = |f: &str, id: &str| {
            ins.classifier(f, id)
                .map(|x| format!("{:.1}", (x as f64 - base as f64) / pairs))
                .unwrap_or_else(|| "-".into())
        };
        let setup = if *n == 64 {
            net("classify_setup", "n_0")
        } else {
            "-".into()
        };
        let _ = writeln!(
            s,
            "| {n} | {:.1} | {} | {} | {setup} |",
            base as f64 / pairs,
            net("classify_exact", &id),
            net("classify_edges", &id),
        );
    }
    s
}

/// Section 3 and the facts the closing note needs.
struct TimeSection {
    text: String,
    /// glisten / euc medians: adaptive in bands, adaptive and blinn with a
    /// whole-frame buffer.
    euc: Option<(f64, f64, f64)>,
    /// The fastest of blinn, cutoff and adaptive in bands, and the medians
    /// of adaptive and of that mode.
    fastest: Option<(ShadingMode, f64, f64)>,
}

fn time_section(target: &Path) -> TimeSection {
    let ids: Vec<(String, String, String)> = ShadingMode::ALL
        .iter()
        .map(|m| {
            (
                m.name().to_string(),
                format!("glisten {}", m.name()),
                format!("{BAND_ROWS} rows"),
            )
        })
        .chain(["blinn", "adaptive"].map(|m| {
            (
                format!("{m}-whole-frame"),
                format!("glisten {m}"),
                format!("{SIZE} rows (whole frame)"),
            )
        }))
        .chain(std::iter::once((
            "euc".to_string(),
            "euc 0.5.3, per-pixel Phong (f32)".to_string(),
            "whole frame".to_string(),
        )))
        .collect();
    let est: Vec<Option<Estimate>> = ids
        .iter()
        .map(|(id, _, _)| read_estimate(target, id))
        .collect();
    let find = |id: &str| {
        ids.iter()
            .position(|(i, _, _)| i == id)
            .and_then(|k| est[k])
    };
    let blinn = find("blinn");
    let euc = find("euc");
    let ns = |t: f64| int(t / f64::from(FRAMES));
    let mut s = format!(
        "### 3a. Time per frame, teapot, n = 64, one light ({FRAMES}-frame turntable per iteration)\n\n\
         Each benchmark ran in several criterion passes, one after the other over all \
         benchmarks, so that load from other work on this shared machine hits different \
         benchmarks in different passes; the table gives the pass with the smallest median, its \
         95% confidence interval, and the largest median of the other passes.\n\n\
         | renderer | band | median ns / frame | 95% CI of the median | slowest pass's median | / glisten blinn (16 rows) | / euc |\n\
         |---|---|--:|---|--:|--:|--:|\n"
    );
    for ((_, name, band), e) in ids.iter().zip(&est) {
        let Some(e) = e else {
            let _ = writeln!(s, "| {name} | {band} | not measured | | | | |");
            continue;
        };
        let _ = writeln!(
            s,
            "| {name} | {band} | {} | {} - {} | {} ({} passes) | {} | {} |",
            ns(e.median),
            ns(e.lower),
            ns(e.upper),
            ns(e.worst_pass),
            e.passes,
            blinn.map(|b| ratio(e.median, b.median)).unwrap_or_default(),
            euc.map(|u| ratio(e.median, u.median)).unwrap_or_default(),
        );
    }
    let agreement = std::fs::read_to_string(
        target
            .join("criterion")
            .join(scenes::TIME_GROUP)
            .join("euc-agreement.txt"),
    )
    .unwrap_or_default();
    let field = |k: &str| {
        agreement
            .lines()
            .find_map(|l| l.strip_prefix(k).and_then(|v| v.strip_prefix('=')))
            .unwrap_or("?")
            .to_string()
    };
    let _ = write!(
        s,
        "\nSame scene check (last turntable frame, glisten blinn vs euc, `benches/time.rs`): \
         {} pixels covered by either, {} by both; over those, the largest per-channel \
         difference averages {} codes (worst {}); {} pixels differ by more than 1 code, {} of \
         them next to the silhouette, where the two rasterizers' coverage rules differ, and the \
         rest (when last inspected) on the steep flanks of the highlight and at internal \
         occlusion edges, where sub-pixel sample positions and depth precision differ.\n",
        field("covered_either"),
        field("covered_both"),
        field("mean_max_channel_difference"),
        field("largest_channel_difference"),
        field("differing_by_more_than_1"),
        field("of_which_at_the_silhouette"),
    );
    let ratios = match (
        find("adaptive"),
        find("adaptive-whole-frame"),
        find("blinn-whole-frame"),
        euc,
    ) {
        (Some(a), Some(aw), Some(bw), Some(u)) => Some((
            a.median / u.median,
            aw.median / u.median,
            bw.median / u.median,
        )),
        _ => None,
    };
    let medians: Option<Vec<(ShadingMode, f64)>> = EXACT_MODES
        .iter()
        .map(|&m| find(m.name()).map(|e| (m, e.median)))
        .collect();
    let fastest = medians.and_then(|ms| {
        let adaptive = ms.iter().find(|(m, _)| *m == ShadingMode::Adaptive)?.1;
        let (m, t) = ms.into_iter().min_by(|a, b| a.1.total_cmp(&b.1))?;
        Some((m, adaptive, t))
    });
    TimeSection {
        text: s,
        euc: ratios,
        fastest,
    }
}

/// The headline numbers and where adaptive is not the fastest.
fn closing(rows: &[Row], ins: &Instructions, s2: &InstructionSection, t: &TimeSection) -> String {
    use ShadingMode::{Adaptive, Blinn, Cutoff, Paper};
    let mut s = String::from("\n## Headline numbers\n\n");
    let headline = row_of(rows, &Case::HEADLINE);
    if let Some(h) = headline {
        let (a, b) = (h.of(Adaptive), h.of(Blinn));
        let _ = writeln!(
            s,
            "- Specular evaluations on the teapot at n = 64: adaptive / blinn = **{}**, \
             adaptive / floor = **{}** (adaptive, like cutoff, evaluates exactly the floor); \
             per-pixel tests, adaptive tested / blinn evaluated = **{}** (cutoff: {}).",
            ratio(
                f64::from(a.specular_evaluated),
                f64::from(b.specular_evaluated)
            ),
            ratio(f64::from(a.specular_evaluated), f64::from(h.floor())),
            ratio(
                f64::from(a.specular_tested),
                f64::from(b.specular_evaluated)
            ),
            ratio(
                f64::from(h.of(Cutoff).specular_tested),
                f64::from(b.specular_evaluated)
            ),
        );
    }
    if let Some(c) = &s2.headline {
        let _ = writeln!(
            s,
            "- Instructions per frame on the teapot at n = 64: adaptive / blinn = **{}**, \
             cutoff / blinn = **{}**, adaptive / lambert = **{}**.",
            ratio(c[3], c[0]),
            ratio(c[2], c[0]),
            ratio(c[3], c[1]),
        );
    }
    if let Some((a, aw, bw)) = t.euc {
        let _ = writeln!(
            s,
            "- Time, glisten / euc on the teapot turntable (medians; below 1: glisten is \
             faster): adaptive in 16-row bands **{a:.2}**; with a whole-frame buffer like \
             euc's, adaptive **{aw:.2}** and blinn (the same shading work as euc) **{bw:.2}**."
        );
    }
    let short: Vec<String> = rows
        .iter()
        .filter(|r| r.of(Paper).specular_evaluated < r.floor())
        .map(|r| {
            format!(
                "{} n = {}{} ({:.1} pairs missed per frame, paper / floor = {})",
                r.name,
                r.case.shininess,
                match r.case.lights {
                    Lights::One => "",
                    Lights::Three => ", 3 lights",
                    Lights::FaceCentre => ", H through a face",
                },
                f64::from(r.floor() - r.of(Paper).specular_evaluated) / f64::from(FRAMES),
                ratio(
                    f64::from(r.of(Paper).specular_evaluated),
                    f64::from(r.floor())
                ),
            )
        })
        .collect();
    if !short.is_empty() {
        let _ = writeln!(
            s,
            "- The paper's edges-only test evaluates fewer terms than the floor, i.e. drops \
             visible highlight pixels, on: {}. That is its documented bug (docs/method.md section 3), \
             not a failure of the check.",
            short.join("; ")
        );
    }

    let per_class = ins
        .classifier("classify_exact", "n_1")
        .zip(ins.classifier("classify_setup", "n_0"))
        .zip(ins.classifier("classify_loop", "n_1"))
        .zip(headline)
        .map(|(((e, st), l), h)| {
            let pairs = f64::from(h.triangles) * f64::from(FRAMES);
            (e as f64 + st as f64 - 2.0 * l as f64) / pairs
        });
    let line = |c: &Contest, other: &str| {
        format!(
            "- {}: {other} {:.3} x adaptive's instructions; {:.1} pixels per rasterized \
             triangle, f_L = {:.2}, {:.1} per-pixel tests saved per (triangle, light) \
             classified\n",
            c.label, c.ratio, c.pixels_per_triangle, c.f_l, c.saved_per_class
        )
    };
    s.push_str("\n### Where adaptive is not the fastest\n\n");
    if s2.losses.is_empty() {
        s.push_str(
            "In instructions adaptive is the cheapest mode within the budget on every row of \
             table 2a.\n",
        );
    } else {
        s.push_str(
            "Plainly: in instructions per frame (table 2a) adaptive is **not** the cheapest mode \
             within the budget on these rows:\n\n",
        );
        for c in &s2.losses {
            s.push_str(&line(c, &format!("{} takes", c.fewest.name())));
        }
    }
    if !s2.wins.is_empty() {
        s.push_str("\nAdaptive is the cheapest on these rows:\n\n");
        for c in &s2.wins {
            s.push_str(&line(c, "the next cheapest mode takes"));
        }
    }
    match t.fastest {
        Some((Adaptive, _, _)) => s.push_str(
            "\nIn time (table 3a, teapot, n = 64, 16-row bands) adaptive is the fastest mode \
             within the budget.\n",
        ),
        Some((m, adaptive, fastest)) => {
            let _ = writeln!(
                s,
                "\nIn time (table 3a, teapot, n = 64, 16-row bands) adaptive is **not** the \
                 fastest mode within the budget: {} is, and adaptive takes {:.2} x its time.{}",
                m.name(),
                adaptive / fastest,
                if s2.wins.iter().any(|c| c.headline) {
                    " That disagrees with the instruction counts, where adaptive is the cheapest \
                     on this scene: callgrind's count weighs neither branch mispredictions nor \
                     the latency of the classifier's 64- and 128-bit products."
                } else {
                    ""
                },
            );
        }
        None => {}
    }
    s.push_str(
        "\nWhy (docs/method.md section 5): the per-triangle test saves the per-pixel cosine tests of \
         the triangles it classes Lambert, but it is paid for every rasterized (triangle, light) \
         in every band the triangle is set up in, Lambert or not, while the per-pixel early-out \
         costs only a dot product, a scaling and a compare a pixel, because the renormalisation \
         is already paid for by the diffuse term. So adaptive beats cutoff only where it saves \
         many tests per triangle: large triangles (many pixels per triangle) that are mostly \
         classed Lambert (large f_L: sharp highlights).",
    );
    if let Some(c) = per_class {
        let _ = write!(
            s,
            " Here one exact classification of a (triangle, light) costs about {c:.0} x86-64 \
             instructions (table 2c: the per-light test plus `TriangleNormals::new`), against \
             docs/method.md's estimate of 27 multiplies.",
        );
    }
    let max_loss = s2
        .losses
        .iter()
        .map(|c| c.saved_per_class)
        .fold(f64::NAN, f64::max);
    let min_win = s2
        .wins
        .iter()
        .map(|c| c.saved_per_class)
        .fold(f64::NAN, f64::min);
    if max_loss < min_win {
        let _ = write!(
            s,
            " On these scenes adaptive wins exactly where it saves at least {min_win:.1} \
             per-pixel tests per (triangle, light) it classifies and loses where it saves \
             {max_loss:.1} or fewer: the measured break-even lies between the two",
        );
        if let Some(c) = per_class {
            let _ = write!(
                s,
                ", so one saved per-pixel test is worth roughly {:.0} to {:.0} instructions of \
                 classification",
                c / min_win,
                c / max_loss
            );
        }
        s.push('.');
    } else if !s2.wins.is_empty() && !s2.losses.is_empty() {
        s.push_str(
            " Tests saved per classification do not separate the wins from the losses cleanly \
             on these scenes (the break-even is near where they overlap): triangles spanning \
             several bands are classified once per band, and the other per-triangle and \
             per-pixel costs differ between meshes.",
        );
    }
    s.push_str(
        " Lambert is cheaper than every mode within the budget by construction (it drops the \
         highlights); paper runs the same classifier minus the inside check, so it costs about \
         what adaptive does while missing highlights.\n",
    );
    s
}

/// The README's benchmark paragraph: the headline rows and a link.
fn readme_section(rows: &[Row], s2: &InstructionSection, t: &TimeSection) -> String {
    use ShadingMode::{Adaptive, Blinn, Cutoff};
    let mut s = String::from(
        "## Benchmarks\n\n\
         [BENCHMARKS.md](BENCHMARKS.md) has the op counts, callgrind instruction counts and \
         criterion times of every mode on six meshes, regenerated by one command, \
         `bash benches/run.sh`. Headline rows, the teapot at 240x240 Rgb565, n = 64, one light, \
         over a 36-frame turntable:\n\n\
         | | blinn | lambert | cutoff | adaptive |\n\
         |---|--:|--:|--:|--:|\n",
    );
    if let Some(h) = row_of(rows, &Case::HEADLINE) {
        let b = f64::from(h.of(Blinn).specular_evaluated);
        let cell =
            |m: ShadingMode, f: &dyn Fn(&glisten::Stats) -> u32| ratio(f64::from(f(h.of(m))), b);
        let _ = writeln!(
            s,
            "| specular terms evaluated / blinn's (floor: {}) | 1 | 0 | {} | {} |",
            ratio(f64::from(h.floor()), b),
            cell(Cutoff, &|x| x.specular_evaluated),
            cell(Adaptive, &|x| x.specular_evaluated),
        );
        let _ = writeln!(
            s,
            "| per-pixel cosine tests / blinn's evaluations | - | 0 | {} | {} |",
            cell(Cutoff, &|x| x.specular_tested),
            cell(Adaptive, &|x| x.specular_tested),
        );
    }
    if let Some(c) = &s2.headline {
        let _ = writeln!(
            s,
            "| instructions per frame / blinn's | 1 | {} | {} | {} |",
            ratio(c[1], c[0]),
            ratio(c[2], c[0]),
            ratio(c[3], c[0]),
        );
    }
    if let Some((a, aw, bw)) = t.euc {
        let _ = write!(
            s,
            "\nTime against the `euc` software renderer with a per-pixel Phong shader on the \
             same scene: glisten / euc = {a:.2} (adaptive, 16-row bands), {aw:.2} (adaptive, \
             whole frame), {bw:.2} (blinn, whole frame).",
        );
    }
    if let Some((m, adaptive, fastest)) = t.fastest.filter(|f| f.0 != Adaptive) {
        let _ = write!(
            s,
            " In time on this teapot scene {} is the fastest mode within the budget (adaptive \
             takes {:.2} x its time).",
            m.name(),
            adaptive / fastest
        );
    }
    if !s2.losses.is_empty() {
        let labels: Vec<&str> = s2.losses.iter().map(|c| c.label.as_str()).collect();
        let _ = write!(
            s,
            " Adaptive is not the fastest mode everywhere: in instructions the per-pixel \
             early-out alone (cutoff) is cheaper on {}, where the per-triangle test costs more \
             than the per-pixel tests it saves (few pixels per triangle, or few triangles classed \
             Lambert); BENCHMARKS.md says \
             where and why.",
            labels.join(", ")
        );
    }
    s.push('\n');
    s
}

/// The markers around the benchmark section in `README.md`.
const README_BEGIN: &str = "<!-- benchmarks: written by `bash benches/run.sh` -->\n";
const README_END: &str = "<!-- end of benchmarks -->\n";

/// Replaces the text between the benchmark markers of the README at `path`
/// with `section`; an error if the markers are missing.
fn splice_readme(path: &str, section: &str) -> std::io::Result<()> {
    let text = std::fs::read_to_string(path)?;
    let (Some(begin), Some(end)) = (text.find(README_BEGIN), text.find(README_END)) else {
        return Err(std::io::Error::other(format!(
            "{path} lacks the lines {README_BEGIN:?} and {README_END:?}"
        )));
    };
    let start = begin + README_BEGIN.len();
    if end < start {
        return Err(std::io::Error::other(format!(
            "{path}: benchmark markers out of order"
        )));
    }
    std::fs::write(path, format!("{}{section}{}", &text[..start], &text[end..]))
}

/// Section 4: the firmware's ablation table, each core commit of issue 8
/// on the Cortex-M cores, copied from `firmware/README.md` ("Speed: the
/// steps of issue 8"), where `firmware/ablation.sh` measures it and the
/// text explains each row. Kept there, beside the firmware that measures
/// it, and repeated here so that both documents give it.
fn firmware_section() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/firmware/README.md");
    let table = std::fs::read_to_string(path).ok().and_then(|text| {
        let (_, steps) = text.split_once("### Speed: the steps of issue 8")?;
        let rows: Vec<&str> = steps
            .lines()
            .skip_while(|l| !l.starts_with("| core commit |"))
            .take_while(|l| l.starts_with('|'))
            .collect();
        (!rows.is_empty()).then(|| rows.join("\n"))
    });
    let mut s =
        String::from("\n## 4. Firmware instructions, step by step (`firmware/ablation.sh`)\n\n");
    match table {
        Some(table) => {
            s.push_str(
                "Adaptive instructions per frame (cutoff in brackets), vertex pass and bands \
                 without the display output, of each core commit of issue 8's speed work, \
                 built with one firmware and run under QEMU with exact instruction counting: \
                 the demo scene (teapot, n = 64, 240x240 in 15-row bands) on the Cortex-M4F \
                 (mps2-an386) and the v6-M build (thumbv6m on mps2-an385), and the peer scene \
                 (`../shared/meshes/teapot.obj`, mean of frames 8..39) on the M4F, the M3 \
                 (thumbv7m) and the v6-M build. Copied from \
                 [firmware/README.md](firmware/README.md#speed-the-steps-of-issue-8), which \
                 says how each row was measured and what each step did.\n\n",
            );
            s.push_str(&table);
            s.push('\n');
        }
        None => s.push_str("(`firmware/README.md` has no ablation table.)\n"),
    }
    s
}

/// Writes the whole report to `path` and, with `readme`, the README's
/// benchmark section into that README, between its markers.
pub fn write(
    path: &str,
    readme: Option<&str>,
    rows: &[Row],
    failures: &[String],
) -> std::io::Result<()> {
    let target = scenes::target_dir();
    let ins = read_instructions(&target);
    let section2 = instruction_section(rows, &ins);
    let times = time_section(&target);
    let mut s = String::new();
    s.push_str("# glisten benchmarks\n\n");
    s.push_str(
        "Generated by `bash benches/run.sh`; do not edit by hand, rerun it. Op counts and \
         instruction counts are deterministic (the same on every run of the same code); times \
         are medians on a shared machine and only their ratios mean much.\n\n",
    );
    s.push_str(&provenance());
    let _ = write!(
        s,
        "\n## The scenes and what is counted\n\n\
         Every scene is glisten's demo scene (`glisten::setup::demo`: a 40 degree camera 3.3 \
         units from the model fitted to the unit sphere, ambient 0.3, the white demo light from \
         the upper left front) at {SIZE}x{SIZE} Rgb565, `Material::PLASTIC` with shininess n, \
         over a {FRAMES}-frame turntable (one full turn, tilted 15 degrees), rendered in bands of \
         {BAND_ROWS} rows (15 KiB of band memory) with `Frame::draw_binned` into a frame buffer. Meshes: glisten's \
         built-in Utah teapot, the OBJ files `teapot.obj`, `suzanne.obj` and `spot.obj` of \
         `../shared/meshes/` (loaded as `glisten-sim --mesh FILE.obj` loads them: seams welded, \
         smooth angle-weighted normals), a 48x24 UV sphere and a coarse \
         12x6 sphere. The three-light row adds a warm fill light and a cool rim light to the \
         demo light. The default budget (`Budget::HALVES`) gives half an LSB to the skipped \
         specular terms, split between the lights (a sixth each with three), and half to the \
         Gouraud tier's approximation of the diffuse term.\n\n\
         Modes (`glisten::ShadingMode`): **blinn** evaluates the specular term on every (pixel, \
         light) pair: the reference. **lambert** never does: the cost floor, not within the \
         budget. **cutoff** tests every pair's cosine against the cut-off per pixel (the early \
         out of docs/method.md section 5) and evaluates only where it reaches it. **adaptive** first \
         classifies each (triangle, light) with the exact test (docs/method.md section 4) and runs \
         the per-pixel test only inside triangles classed Blinn. **paper** is adaptive with the \
         seed paper's edges-only test, which misses highlights inside triangles.\n\n\
         Counters (`glisten::Stats`), as (pixel, light) pairs:\n\n\
         - **floor**: pairs whose specular term is at least the light's share of 1 LSB \
         (`specular_significant`, counted in blinn mode). Any method within the budget must \
         evaluate at least these.\n\
         - **evaluated**: pairs whose `pow` ran (`specular_evaluated`): every pair in blinn; in \
         cutoff, adaptive and paper only where the per-pixel cosine reaches the cut-off. Because \
         that early-out is exact, cutoff and adaptive both evaluate exactly the floor; paper \
         evaluates less where its classifier wrongly skipped a triangle.\n\
         - **tested**: pairs that ran the per-pixel cosine test (`specular_tested`): the real \
         per-pixel specular work of cutoff, adaptive and paper. Cutoff tests every pair; \
         adaptive only those in triangles classed Blinn. Adaptive and cutoff differ here and in \
         the per-triangle classification they pay for it, not in what they evaluate.\n\
         - **f_L**: share of rasterized triangles adaptive classes Lambert for every light. \
         docs/method.md section 5 puts the break-even of the per-triangle test at about 9 / f_L \
         pixels per triangle: with fewer, the per-pixel early-out alone (cutoff) should be \
         cheaper.\n\n\
         The op-count check (CI: `cargo bench --bench ops`) fails if, on any frame of any scene, \
         adaptive or cutoff evaluates fewer specular terms than the floor or more than blinn, or \
         tests more pairs than blinn evaluates, or blinn's audit finds a significant term in a \
         triangle the exact classifier calls Lambert. Paper evaluating fewer than the floor is \
         its known bug, recorded (paper / floor < 1), not a failure.\n\n"
    );
    s.push_str("## 1. Op counts (the renderer's counters, per frame)\n\n");
    s.push_str(&op_tables(rows));
    if failures.is_empty() {
        s.push_str("\nCheck: passed on every frame.\n");
    } else {
        let _ = writeln!(s, "\nCheck: **{} failures**:\n", failures.len());
        for f in failures {
            let _ = writeln!(s, "- {f}");
        }
    }
    s.push_str(
        "\n## 2. Instruction counts (callgrind through gungraun, `benches/instructions.rs`)\n\n\
         x86-64 instructions (callgrind `Ir`) for the whole turntable, setup excluded, divided \
         by the frame count; every mesh at n = 64 with one light, and the teapot also at n = 8 \
         and 512 and with three lights. \"Fewest within budget\" is the cheapest of blinn, \
         cutoff and adaptive (lambert and paper are not within 1 LSB).\n\n",
    );
    s.push_str(&section2.text);
    s.push_str("\n## 3. Time (criterion, `benches/time.rs`)\n\n");
    s.push_str(
        "The euc peer renders the same teapot mesh (glisten's quantised positions and normals, \
         converted to f32), pose, camera, material and light with a per-pixel Phong fragment \
         shader written in `benches/time.rs`: it renormalises the interpolated normal and \
         evaluates the Blinn term with `powi(n)` on every covered pixel (full Blinn, like \
         glisten's blinn mode), into a whole-frame u16 Rgb565 colour buffer and f32 depth \
         buffer. Both run single-threaded on the same core type, built by the same `cargo \
         bench` (release, default target features).\n\n",
    );
    s.push_str(&times.text);
    s.push_str(&firmware_section());
    s.push_str(&closing(rows, &ins, &section2, &times));
    if let Some(readme) = readme {
        splice_readme(readme, &readme_section(rows, &section2, &times))?;
    }
    std::fs::write(path, s)
}
