//! The counters as a table (standard output) and as the `--stats-json`
//! object.

use std::fmt::Write as _;

use crate::run::{Comparison, Totals};

/// The keys of the `--stats-json` object, in order, with their values:
/// every counter of [`glisten::Stats`] but `specular_missed` (the simulator
/// never audits), plus `max_diff` and `pixels_differing` with `--compare`.
pub fn entries(
    totals: &Totals,
    comparison: Option<&Comparison>,
) -> Vec<(&'static str, Option<u64>)> {
    let t = &totals.stats;
    let n = |v: u32| Some(u64::from(v));
    let mut entries = vec![
        ("frames", Some(totals.frames)),
        ("triangles", n(t.triangles)),
        ("triangles_culled", n(t.triangles_culled)),
        ("triangles_clipped", n(t.triangles_clipped)),
        ("triangles_rasterized", n(t.triangles_rasterized)),
        ("triangles_blinn", n(t.triangles_blinn)),
        ("triangles_lambert", n(t.triangles_lambert)),
        ("triangles_gouraud", n(t.triangles_gouraud)),
        ("pixels_shaded", n(t.pixels_shaded)),
        ("pixels_gouraud", n(t.pixels_gouraud)),
        ("specular_evaluated", n(t.specular_evaluated)),
        ("specular_skipped", n(t.specular_skipped)),
        ("specular_tested", n(t.specular_tested)),
        (
            "specular_significant",
            t.specular_significant.map(u64::from),
        ),
    ];
    if let Some(c) = comparison {
        entries.push(("max_diff", Some(u64::from(c.max_diff))));
        entries.push(("pixels_differing", Some(c.pixels_differing)));
    }
    entries
}

/// The `--stats-json` object: one line, integer values, `null` for
/// `specular_significant` when no blinn-mode render gave it.
pub fn json(totals: &Totals, comparison: Option<&Comparison>) -> String {
    let fields: Vec<String> = entries(totals, comparison)
        .into_iter()
        .map(|(key, value)| match value {
            Some(v) => format!("\"{key}\": {v}"),
            None => format!("\"{key}\": null"),
        })
        .collect();
    format!("{{{}}}\n", fields.join(", "))
}

/// The counters as a table: the totals and, for a turntable, the mean per
/// frame; then the share of specular terms skipped.
pub fn table(totals: &Totals, comparison: Option<&Comparison>, lights: usize) -> String {
    let mut out = String::new();
    let per_frame = totals.frames > 1;
    let _ = write!(out, "{:<22} {:>12}", "counter", "total");
    if per_frame {
        let _ = write!(out, " {:>12}", "per frame");
    }
    out.push('\n');
    for (key, value) in entries(totals, comparison) {
        let _ = write!(out, "{key:<22} ");
        match value {
            Some(v) => {
                let _ = write!(out, "{v:>12}");
                let averaged = !matches!(key, "frames" | "max_diff");
                if per_frame && averaged {
                    let _ = write!(out, " {:>12.1}", v as f64 / totals.frames as f64);
                }
            }
            None => {
                let _ = write!(out, "{:>12}", "n/a");
            }
        }
        out.push('\n');
    }
    let t = &totals.stats;
    let pairs = u64::from(t.pixels_shaded) * lights as u64;
    if pairs > 0 {
        let _ = writeln!(
            out,
            "specular terms skipped: {:.1}% of {} (pixel, light) pairs",
            100.0 * f64::from(t.specular_skipped) / pairs as f64,
            pairs
        );
    }
    if t.triangles_rasterized > 0 {
        let _ = writeln!(
            out,
            "triangles classed Blinn: {:.1}% of those rasterized",
            100.0 * f64::from(t.triangles_blinn) / f64::from(t.triangles_rasterized)
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_has_exactly_the_keys() {
        let t = Totals {
            frames: 2,
            stats: glisten::Stats::default(),
        };
        let j = json(&t, None);
        assert!(j.contains("\"specular_significant\": null"), "{j}");
        assert!(!j.contains("max_diff"));
        let c = Comparison {
            max_diff: 1,
            pixels_differing: 7,
        };
        let j = json(&t, Some(&c));
        assert!(
            j.contains("\"max_diff\": 1, \"pixels_differing\": 7}"),
            "{j}"
        );
        assert_eq!(entries(&t, Some(&c)).len(), 16);
    }
}
