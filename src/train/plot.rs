//! The learning curve as CSV and as a PNG chart drawn with [`plotters`].
//!
//! The chart has two panels against environment samples: on top the deterministic
//! evaluation score (blue dots joined by a line) beside ideal retargeting's score on the same
//! robots (a red dashed line) and the evaluation kept (a ring), and below it the rollouts' mean per-step reward × 2000 (grey: the
//! stochastic policy while it explores), each with a title, axis labels and, on top, a
//! legend.
//!
//! It used to be drawn by hand (pixel lines, dots and a 3×5 digit font); plotters was
//! asked for so that the axes, tick labels and legends are a well-kept library's. Only
//! its bitmap backend and line series are built (no system fonts, no `image` crate):
//! plotters draws into an RGB buffer, which the `png` crate encodes, and its text uses
//! DejaVu Sans, embedded from `assets/fonts` and rasterised by `ab_glyph` (an ASCII subset
//! made by `scripts/font-subset`, which also says how it keeps plotters from losing the
//! glyphs' left bearings; licence beside it). The same curve gives the same bytes.

use std::ops::Range;
use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use super::{CurvePoint, EVAL_STEPS};
use crate::policy::contract::Results;

/// What the evaluation curve is measured against.
#[derive(Clone, Copy, Debug)]
pub struct Reference {
    /// Ideal retargeting's score on the robots the evaluations score (their mean).
    pub retarget: f64,
    /// How many robots each evaluation scores (1 on signbot's body).
    pub robots: usize,
    /// The update whose agent was kept (0: the untrained one, which has no point).
    pub kept_update: usize,
}

impl Reference {
    /// From a contract's results: on a robot's body the evaluations are the mean over
    /// `results.robots`, so retargeting's line is its mean over the same robots.
    pub fn of(results: &Results) -> Self {
        let robots = results.robots.len();
        let retarget = if robots == 0 {
            results.retarget_score
        } else {
            results.robots.iter().map(|r| r.retarget_score).sum::<f64>() / robots as f64
        };
        Reference {
            retarget,
            robots: robots.max(1),
            kept_update: results.best_update,
        }
    }
}

/// The curve as CSV, one row per update.
pub fn csv(curve: &[CurvePoint]) -> String {
    let mut s = String::from(
        "update,timesteps,seconds,mean_reward,eval_score,policy_loss,value_loss,approx_kl,clip_fraction,std\n",
    );
    for p in curve {
        s.push_str(&format!(
            "{},{},{:.3},{:.6},{},{:.6},{:.6},{:.6},{:.4},{:.5}\n",
            p.update,
            p.timesteps,
            p.seconds,
            p.mean_reward,
            p.eval_score.map(|v| format!("{v:.3}")).unwrap_or_default(),
            p.policy_loss,
            p.value_loss,
            p.approx_kl,
            p.clip_fraction,
            p.std
        ));
    }
    s
}

/// The picture's size in pixels.
const W: u32 = 720;
const H: u32 = 560;
/// The first pixel row of the bottom panel.
const SPLIT: u32 = 330;

/// The font family every text of the chart asks for ("sans-serif" is plotters' default).
const FONT: &str = "sans-serif";
use crate::render::DEJAVU_SANS;

const BLUE: RGBColor = RGBColor(31, 90, 200);
const RED: RGBColor = RGBColor(210, 40, 40);
/// The rollouts' line: a grey with a touch of blue, so no anti-aliased black text matches it.
const GREY: RGBColor = RGBColor(120, 124, 136);
const INK: RGBColor = RGBColor(40, 40, 40);

/// What drawing into the in-memory bitmap can fail with.
type DrawError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;
/// A panel's chart: samples across, values up.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Registers the embedded font with plotters, once per process.
fn register_fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        assert!(
            register_font(FONT, FontStyle::Normal, DEJAVU_SANS).is_ok(),
            "the embedded DejaVu Sans is a valid font"
        );
    });
}

/// A sample count as a tick label: 0, 250k, 500k, 1M, 1.5M, 2M.
fn samples_label(v: f64) -> String {
    let short = |x: f64| {
        let s = format!("{x:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    if v.abs() >= 1e6 {
        format!("{}M", short(v / 1e6))
    } else if v.abs() >= 1e3 {
        format!("{}k", short(v / 1e3))
    } else {
        format!("{v:.0}")
    }
}

/// Where the samples axis ends: the last update's samples rounded up to a quarter of their
/// power of ten (1998848 → 2M, 1.1M → 1.25M), so the axis closes on a round tick.
fn samples_axis_end(samples: u64) -> f64 {
    let v = (samples as f64).max(1.0);
    let quarter = 10f64.powf(v.log10().floor()) / 4.0;
    (v / quarter).ceil() * quarter
}

/// The y range that holds `values`, padded by 8 % (at least 0.05) on both sides;
/// 0..2000 when there is no finite value.
fn value_range(values: impl IntoIterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return 0.0..EVAL_STEPS as f64;
    }
    let pad = ((hi - lo) * 0.08).max(0.05);
    lo - pad..hi + pad
}

/// A y tick label with as many decimals as a sixth of the range needs.
fn value_label(v: f64, range: &Range<f64>) -> String {
    let step = (range.end - range.start) / 6.0;
    let decimals = (-step.log10()).ceil().clamp(0.0, 4.0) as usize;
    format!("{v:.decimals$}")
}

/// Draws one panel's frame (title, grid, tick labels, axis labels) and returns the chart
/// to draw the series on.
fn panel<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    title: &str,
    x: Range<f64>,
    y: Range<f64>,
    y_desc: &str,
) -> Result<Chart<'a, 'b>, DrawError> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 17).into_font().color(&INK))
        .margin(8)
        .margin_right(18)
        .x_label_area_size(38)
        .y_label_area_size(68)
        .build_cartesian_2d(x, y.clone())?;
    chart
        .configure_mesh()
        .x_labels(6)
        .y_labels(6)
        .x_label_formatter(&|v| samples_label(*v))
        .y_label_formatter(&|v| value_label(*v, &y))
        .x_desc("samples")
        .y_desc(y_desc)
        .label_style((FONT, 13).into_font().color(&INK))
        .axis_desc_style((FONT, 14).into_font().color(&INK))
        .axis_style(INK)
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(TRANSPARENT)
        .draw()?;
    Ok(chart)
}

/// Draws the chart into `rgb` (W × H, 3 bytes a pixel, row by row).
fn draw(rgb: &mut [u8], curve: &[CurvePoint], reference: &Reference) -> Result<(), DrawError> {
    register_fonts();
    let retarget = reference.retarget;
    let mean_of = match reference.robots {
        1 => String::new(),
        n => format!(", mean of {n} robots"),
    };
    let kept = curve
        .iter()
        .find(|p| p.update == reference.kept_update)
        .and_then(|p| p.eval_score.map(|s| (p.timesteps as f64, s)));
    let evals: Vec<(f64, f64)> = curve
        .iter()
        .filter_map(|p| p.eval_score.map(|s| (p.timesteps as f64, s)))
        .collect();
    let rollouts: Vec<(f64, f64)> = curve
        .iter()
        .map(|p| (p.timesteps as f64, p.mean_reward * EVAL_STEPS as f64))
        .collect();
    let xmax = samples_axis_end(curve.last().map_or(0, |p| p.timesteps));

    let root = BitMapBackend::with_buffer(rgb, (W, H)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(SPLIT);

    let y = value_range(evals.iter().map(|p| p.1).chain([retarget]));
    let mut chart = panel(
        &top,
        "Evaluation score (deterministic policy)",
        0.0..xmax,
        y,
        &format!("score over {EVAL_STEPS} steps"),
    )?;
    chart
        .draw_series(DashedLineSeries::new(
            [(0.0, retarget), (xmax, retarget)],
            8,
            5,
            RED.stroke_width(2),
        ))?
        .label(format!("ideal retargeting{mean_of} ({retarget:.1})"))
        .legend(|(x, y)| DashedPathElement::new([(x, y), (x + 20, y)], 8, 5, RED.stroke_width(2)));
    chart.draw_series(LineSeries::new(evals.iter().copied(), BLUE))?;
    chart
        .draw_series(evals.iter().map(|&p| Circle::new(p, 3, BLUE.filled())))?
        .label(format!("evaluation{mean_of}"))
        .legend(|(x, y)| {
            EmptyElement::at((x + 10, y))
                + PathElement::new([(-10, 0), (10, 0)], BLUE)
                + Circle::new((0, 0), 3, BLUE.filled())
        });
    // Which evaluation's agent was exported: not always the last or the highest.
    if let Some(p) = kept {
        chart
            .draw_series([Circle::new(p, 7, INK.stroke_width(2))])?
            .label(format!("kept (update {})", reference.kept_update))
            .legend(|(x, y)| Circle::new((x + 10, y), 6, INK.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .margin(10)
        .label_font((FONT, 13).into_font().color(&INK))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(190, 190, 190))
        .draw()?;

    let y = value_range(rollouts.iter().map(|p| p.1));
    let mut chart = panel(
        &bottom,
        &format!("Rollouts' mean reward × {EVAL_STEPS} (exploring policy)"),
        0.0..xmax,
        y,
        &format!("reward × {EVAL_STEPS}"),
    )?;
    chart.draw_series(LineSeries::new(rollouts.iter().copied(), GREY))?;
    root.present()?;
    Ok(())
}

/// The plot as PNG bytes: the evaluation score beside retargeting's and the one kept (top)
/// and the rollouts' mean reward × 2000 (bottom), against samples.
pub fn png(curve: &[CurvePoint], reference: &Reference) -> Vec<u8> {
    let mut rgb = vec![255; (W * H * 3) as usize];
    draw(&mut rgb, curve, reference).expect("plotting into memory");
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, W, H);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().expect("in-memory PNG");
        w.write_image_data(&rgb).expect("in-memory PNG");
    }
    out
}

/// Reads back a curve written by [`csv`] (to redraw a plot).
pub fn read_csv(text: &str) -> Result<Vec<CurvePoint>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let bad = |what: &str| format!("line {}: {what}", i + 1);
        if f.len() != 10 {
            return Err(bad(&format!("{} fields, expected 10", f.len())));
        }
        let num = |k: usize| {
            f[k].parse::<f64>()
                .map_err(|_| bad(&format!("field {} is not a number", k + 1)))
        };
        out.push(CurvePoint {
            update: num(0)? as usize,
            timesteps: num(1)? as u64,
            seconds: num(2)?,
            mean_reward: num(3)?,
            eval_score: if f[4].is_empty() { None } else { Some(num(4)?) },
            policy_loss: num(5)?,
            value_loss: num(6)?,
            approx_kl: num(7)?,
            clip_fraction: num(8)?,
            std: num(9)?,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(update: usize, eval: Option<f64>) -> CurvePoint {
        CurvePoint {
            update,
            timesteps: update as u64 * 1000,
            seconds: update as f64,
            mean_reward: 0.99,
            eval_score: eval,
            policy_loss: 0.0,
            value_loss: 0.0,
            approx_kl: 0.0,
            clip_fraction: 0.0,
            std: 0.05,
        }
    }

    fn on_one_robot(retarget: f64) -> Reference {
        Reference {
            retarget,
            robots: 1,
            kept_update: 0,
        }
    }

    #[test]
    fn on_a_robots_body_retargeting_is_drawn_as_its_mean_over_the_evaluated_robots() {
        use crate::policy::contract::RobotScore;
        let robot = |name: &str, score, retarget_score| RobotScore {
            robot: name.into(),
            score,
            retarget_score,
        };
        let mut results = Results {
            score: 1819.0,
            retarget_score: 1800.0,
            robots: vec![
                robot("described", 1819.0, 1800.0),
                robot("soft", 1600.0, 1500.0),
            ],
            initial_score: 1650.0,
            final_score: 1700.0,
            steps: EVAL_STEPS,
            samples: 1000,
            wall_s: 1.0,
            best_update: 25,
            seed: 0,
        };
        let r = Reference::of(&results);
        assert_eq!((r.retarget, r.robots, r.kept_update), (1650.0, 2, 25));
        results.robots.clear();
        let r = Reference::of(&results);
        assert_eq!((r.retarget, r.robots), (1800.0, 1));
    }

    #[test]
    fn the_kept_evaluation_is_ringed() {
        let curve: Vec<CurvePoint> = (1..=20)
            .map(|u| point(u, Some(1990.0 + u as f64)))
            .collect();
        let ink = |kept_update| {
            let r = Reference {
                kept_update,
                ..on_one_robot(1993.0)
            };
            let (_, _, rgb) = decode(&png(&curve, &r));
            pixels(&rgb, INK)
        };
        let (plain, ringed) = (ink(0), ink(10));
        // The ring, and its legend entry's ring and text, in the top panel only.
        let plain: std::collections::HashSet<_> = plain.into_iter().collect();
        let added: Vec<_> = ringed.iter().filter(|p| !plain.contains(p)).collect();
        assert!(added.len() > 40, "{} pixels added", added.len());
        assert!(added.iter().all(|p| p.1 < SPLIT));
    }

    #[test]
    fn csv_has_a_row_per_update_and_blank_scores_where_not_evaluated() {
        let s = csv(&[point(1, None), point(2, Some(1995.5))]);
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[1].split(',').nth(4), Some(""));
        assert_eq!(lines[2].split(',').nth(4), Some("1995.500"));
    }

    #[test]
    fn csv_reads_back() {
        let curve = [point(1, None), point(2, Some(1995.5))];
        let back = read_csv(&csv(&curve)).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[1].eval_score, Some(1995.5));
        assert_eq!(back[0].eval_score, None);
        assert!(read_csv("h\n1,2,3\n").unwrap_err().contains("line 2"));
    }

    /// The decoded picture: width, height and RGB bytes.
    fn decode(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
        let mut r = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        buf.truncate(info.buffer_size());
        (info.width, info.height, buf)
    }

    /// The pixels of colour `c` as (x, y).
    fn pixels(rgb: &[u8], c: RGBColor) -> Vec<(u32, u32)> {
        rgb.chunks(3)
            .enumerate()
            .filter(|(_, p)| *p == [c.0, c.1, c.2])
            .map(|(i, _)| (i as u32 % W, i as u32 / W))
            .collect()
    }

    fn median(mut v: Vec<u32>) -> u32 {
        v.sort_unstable();
        v[v.len() / 2]
    }

    #[test]
    fn plot_is_a_png_with_the_curve_drawn() {
        // Scores 1990 for the first half, 1996 for the second; retargeting's 1993 halfway.
        let curve: Vec<CurvePoint> = (1..=20)
            .map(|u| point(u, Some(if u <= 10 { 1990.0 } else { 1996.0 })))
            .collect();
        let (w, h, rgb) = decode(&png(&curve, &on_one_robot(1993.0)));
        assert_eq!((w, h), (W, H));

        let blue = pixels(&rgb, BLUE);
        assert!(blue.len() > 200, "evaluation dots drawn: {}", blue.len());
        assert!(
            blue.iter().all(|p| p.1 < SPLIT),
            "evaluation in the top panel"
        );
        let grey = pixels(&rgb, GREY);
        assert!(grey.len() > 200, "rollout line drawn: {}", grey.len());
        assert!(
            grey.iter().all(|p| p.1 >= SPLIT),
            "rollouts in the bottom panel"
        );

        // The dashed line: the row with the most red, red over more than a third of the width.
        let red = pixels(&rgb, RED);
        let mut per_row = vec![0u32; H as usize];
        for p in &red {
            per_row[p.1 as usize] += 1;
        }
        let (row, n) = (0..H)
            .map(|y| (y, per_row[y as usize]))
            .max_by_key(|r| r.1)
            .unwrap();
        assert!(
            n > W / 3,
            "a dashed line across the panel: {n} red pixels in row {row}"
        );
        // It lies halfway between the low scores (left quarter) and the high (right quarter).
        let low = median(blue.iter().filter(|p| p.0 < W / 4).map(|p| p.1).collect());
        let high = median(
            blue.iter()
                .filter(|p| p.0 > W * 3 / 4)
                .map(|p| p.1)
                .collect(),
        );
        assert!(high + 40 < low, "1996 drawn above 1990: rows {high}, {low}");
        assert!(
            row.abs_diff((low + high) / 2) <= 2,
            "retargeting's 1993 halfway between 1990 (row {low}) and 1996 (row {high}): row {row}"
        );
    }

    #[test]
    fn plot_is_the_same_bytes_for_the_same_curve() {
        let curve = [
            point(1, None),
            point(2, Some(1995.5)),
            point(3, Some(1997.0)),
        ];
        let r = on_one_robot(1996.0);
        assert_eq!(png(&curve, &r), png(&curve, &r));
        let (w, h, _) = decode(&png(&[], &r));
        assert_eq!((w, h), (W, H), "an empty curve is still a chart");
    }

    #[test]
    fn samples_axis_ends_on_a_round_tick_and_ticks_read_short() {
        assert_eq!(samples_axis_end(1_998_848), 2e6);
        assert_eq!(samples_axis_end(1_100_000), 1.25e6);
        assert_eq!(samples_axis_end(0), 1.0);
        let labels: Vec<String> = [0.0, 250e3, 500e3, 1e6, 1.5e6, 2e6]
            .into_iter()
            .map(samples_label)
            .collect();
        assert_eq!(labels, ["0", "250k", "500k", "1M", "1.5M", "2M"]);
    }
}
