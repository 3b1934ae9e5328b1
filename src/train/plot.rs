//! The learning curve as CSV and as a small PNG plot (no plotting library: a few lines,
//! dots and a 3×5 digit font are all it needs).
//!
//! The plot shows, against environment samples, the deterministic evaluation score (blue
//! dots) beside ideal retargeting's score (red dashes), and below it the rollouts' mean
//! per-step reward × 2000 (grey: the stochastic policy while it explores).

use super::{CurvePoint, EVAL_STEPS};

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

const W: usize = 720;
const H: usize = 560;
const LEFT: usize = 70;
const RIGHT: usize = 20;
const TOP: usize = 24;
const BOTTOM: usize = 40;

const WHITE: [u8; 3] = [255, 255, 255];
const AXIS: [u8; 3] = [40, 40, 40];
const GRID: [u8; 3] = [225, 225, 225];
const BLUE: [u8; 3] = [31, 90, 200];
const GREY: [u8; 3] = [150, 150, 150];
const RED: [u8; 3] = [210, 40, 40];

struct Canvas {
    px: Vec<u8>,
}

impl Canvas {
    fn new() -> Self {
        Canvas {
            px: WHITE.iter().copied().cycle().take(W * H * 3).collect(),
        }
    }

    fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if (0..W as i64).contains(&x) && (0..H as i64).contains(&y) {
            let i = (y as usize * W + x as usize) * 3;
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3], dash: bool) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
        for i in 0..=n {
            if dash && (i / 6) % 2 == 1 {
                continue;
            }
            let u = i as f64 / n as f64;
            self.set(
                (x0 + (x1 - x0) * u).round() as i64,
                (y0 + (y1 - y0) * u).round() as i64,
                c,
            );
        }
    }

    fn dot(&mut self, (x, y): (f64, f64), c: [u8; 3]) {
        for dx in -2..=2 {
            for dy in -2..=2 {
                if dx * dx + dy * dy <= 5 {
                    self.set(x.round() as i64 + dx, y.round() as i64 + dy, c);
                }
            }
        }
    }

    /// Draws `text` (digits, letters, `.,-()`) at 2× scale with its top left at (x, y).
    fn text(&mut self, x: i64, y: i64, text: &str, c: [u8; 3]) {
        for (k, ch) in text.chars().enumerate() {
            let rows = glyph(ch);
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..3 {
                    if bits & (0b100 >> col) != 0 {
                        for (sx, sy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            self.set(x + (k as i64 * 4 + col) * 2 + sx, y + r as i64 * 2 + sy, c);
                        }
                    }
                }
            }
        }
    }
}

fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        '-' => [0, 0, 7, 0, 0],
        'k' => [4, 5, 6, 5, 5],
        '(' => [1, 2, 2, 2, 1],
        ')' => [4, 2, 2, 2, 4],
        ',' => [0, 0, 0, 2, 4],
        c if c.is_ascii_alphabetic() => LETTERS[(c.to_ascii_uppercase() as u8 - b'A') as usize],
        _ => [0; 5],
    }
}

/// A to Z, 3 × 5 pixels, rows top to bottom, bit 2 the left column.
const LETTERS: [[u8; 5]; 26] = [
    [2, 5, 7, 5, 5],
    [6, 5, 6, 5, 6],
    [3, 4, 4, 4, 3],
    [6, 5, 5, 5, 6],
    [7, 4, 6, 4, 7],
    [7, 4, 6, 4, 4],
    [3, 4, 5, 5, 3],
    [5, 5, 7, 5, 5],
    [7, 2, 2, 2, 7],
    [1, 1, 1, 5, 2],
    [5, 5, 6, 5, 5],
    [4, 4, 4, 4, 7],
    [5, 7, 7, 5, 5],
    [6, 5, 5, 5, 5],
    [2, 5, 5, 5, 2],
    [6, 5, 6, 4, 4],
    [2, 5, 5, 6, 3],
    [6, 5, 6, 5, 5],
    [3, 4, 2, 1, 6],
    [7, 2, 2, 2, 2],
    [5, 5, 5, 5, 7],
    [5, 5, 5, 5, 2],
    [5, 5, 7, 7, 5],
    [5, 5, 2, 5, 5],
    [5, 5, 2, 2, 2],
    [7, 1, 2, 4, 7],
];

fn samples_label(v: f64) -> String {
    if v >= 1e6 {
        format!("{:.1}M", v / 1e6)
    } else if v >= 1e3 {
        format!("{:.0}k", v / 1e3)
    } else {
        format!("{v:.0}")
    }
}

/// One series of a panel.
struct Series<'a> {
    points: &'a [(f64, f64)],
    color: [u8; 3],
    dots: bool,
}

/// Draws a panel `top..top + height` pixels high: grid, labels, a dashed reference line
/// and the series, all against the same x range.
fn panel(
    c: &mut Canvas,
    top: usize,
    height: usize,
    series: &[Series],
    reference: Option<f64>,
    xmax: f64,
) {
    let ys = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain(reference)
        .filter(|v| v.is_finite());
    let (mut lo, mut hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (0.0, EVAL_STEPS as f64);
    }
    let pad = ((hi - lo) * 0.08).max(0.05);
    let (lo, hi) = (lo - pad, hi + pad);
    let (pw, ph) = ((W - LEFT - RIGHT) as f64, height as f64);
    let map = |(x, y): (f64, f64)| {
        (
            LEFT as f64 + x / xmax * pw,
            top as f64 + (hi - y) / (hi - lo) * ph,
        )
    };
    for i in 0..=4 {
        let y = lo + (hi - lo) * i as f64 / 4.0;
        let (_, py) = map((0.0, y));
        c.line((LEFT as f64, py), ((W - RIGHT) as f64, py), GRID, false);
        let label = if hi - lo < 2.0 {
            format!("{y:.2}")
        } else if hi - lo < 20.0 {
            format!("{y:.1}")
        } else {
            format!("{y:.0}")
        };
        c.text(4, py as i64 - 5, &label, AXIS);
    }
    for i in 0..=5 {
        let (px, _) = map((xmax * i as f64 / 5.0, lo));
        c.line((px, top as f64), (px, (top + height) as f64), GRID, false);
    }
    let origin = map((0.0, lo));
    c.line(origin, map((xmax, lo)), AXIS, false);
    c.line(origin, map((0.0, hi)), AXIS, false);
    if let Some(r) = reference {
        c.line(map((0.0, r)), map((xmax, r)), RED, true);
    }
    for s in series {
        for w in s.points.windows(2) {
            c.line(map(w[0]), map(w[1]), s.color, false);
        }
        if s.dots {
            for p in s.points {
                c.dot(map(*p), s.color);
            }
        }
    }
}

/// The plot as PNG bytes: the evaluation score beside retargeting's (top) and the rollouts'
/// mean reward × 2000 (bottom), against samples.
pub fn png(curve: &[CurvePoint], retarget: f64) -> Vec<u8> {
    let mut c = Canvas::new();
    let evals: Vec<(f64, f64)> = curve
        .iter()
        .filter_map(|p| p.eval_score.map(|s| (p.timesteps as f64, s)))
        .collect();
    let rollouts: Vec<(f64, f64)> = curve
        .iter()
        .map(|p| (p.timesteps as f64, p.mean_reward * EVAL_STEPS as f64))
        .collect();
    let xmax = curve
        .last()
        .map(|p| p.timesteps as f64)
        .unwrap_or(1.0)
        .max(1.0);
    let split = TOP + (H - TOP - BOTTOM) * 3 / 5;
    c.text(
        LEFT as i64,
        4,
        "EVALUATION SCORE (RETARGETING DASHED)",
        AXIS,
    );
    c.text(
        LEFT as i64,
        split as i64 - 16,
        "ROLLOUT MEAN REWARD x 2000",
        AXIS,
    );
    panel(
        &mut c,
        TOP,
        split - TOP - 30,
        &[Series {
            points: &evals,
            color: BLUE,
            dots: true,
        }],
        Some(retarget),
        xmax,
    );
    panel(
        &mut c,
        split,
        H - BOTTOM - split,
        &[Series {
            points: &rollouts,
            color: GREY,
            dots: false,
        }],
        None,
        xmax,
    );
    for i in 0..=5 {
        let x = xmax * i as f64 / 5.0;
        let px = LEFT as f64 + x / xmax * (W - LEFT - RIGHT) as f64;
        c.text(
            px as i64 - 10,
            (H - BOTTOM + 8) as i64,
            &samples_label(x),
            AXIS,
        );
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, W as u32, H as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().expect("in-memory PNG");
        w.write_image_data(&c.px).expect("in-memory PNG");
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

    #[test]
    fn plot_is_a_png_with_the_curve_drawn() {
        let bytes = png(&[point(1, Some(1990.0)), point(2, Some(1996.0))], 1993.0);
        let dec = png::Decoder::new(std::io::Cursor::new(&bytes));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size()];
        r.next_frame(&mut buf).unwrap();
        let count = |c: [u8; 3]| buf.chunks(3).filter(|p| *p == c).count();
        assert!(count(BLUE) > 100, "evaluation line drawn");
        assert!(count(RED) > 100, "retargeting line drawn");
        assert!(count(GREY) > 100, "rollout line drawn");
    }
}
