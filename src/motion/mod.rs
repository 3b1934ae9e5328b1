//! Reference motions: a clip of joint positions over time, its file format and importers.
//!
//! A [`Clip`] holds one position per DoF of the model per frame, at a fixed frame rate.
//! Between frames the pose is interpolated linearly; velocities are the finite difference of
//! the two frames around the time asked for (DeepMimic's convention). A looping clip (`wrap`)
//! interpolates from its last frame back to its first, so the pose is continuous across the
//! seam.

pub mod asllex;
pub mod deepmimic;
pub mod demo;
pub mod fingerspelling;
pub mod frankmocap;
pub mod handform;
pub mod handshape;
pub mod holistic;
pub mod library;
pub mod pickle;
pub mod pose;
pub mod sign;
pub mod transfer;

use crate::model::Model;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` field of a clip file.
pub const CLIP_FORMAT: &str = "signbot-clip";
/// The clip file version this build writes and reads.
pub const CLIP_VERSION: u32 = 1;

/// Errors reading, writing or checking motions.
#[derive(Debug, thiserror::Error)]
pub enum MotionError {
    /// The file could not be read or written, or is not valid JSON or misses a field (the
    /// message has line and column).
    #[error(transparent)]
    File(#[from] crate::file::FileError),
    /// A value in the file is unusable.
    #[error("{path}: {place}: {problem}")]
    Bad {
        /// The file.
        path: String,
        /// Where: a field, or frame and column.
        place: String,
        /// What is wrong.
        problem: String,
    },
}

/// What happens after the last frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LoopMode {
    /// Play again from the first frame, interpolating last → first.
    Wrap,
    /// Hold the last frame.
    None,
    /// Play again from the first frame without passing between the two (DeepMimic's loop,
    /// the authors' environment): a period of n − 1 frame intervals, the last frame's pose
    /// jumps to the first's.
    Restart,
}

crate::choice::choice!(LoopMode, "loop mode", {
    LoopMode::None => "none",
    LoopMode::Wrap => "wrap",
    LoopMode::Restart => "restart",
});

/// A reference motion in the model's joint space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clip {
    /// Always [`CLIP_FORMAT`].
    pub format: String,
    /// File version, [`CLIP_VERSION`].
    pub version: u32,
    /// Short name (for example the sign's gloss).
    pub name: String,
    /// Frames per second.
    pub fps: f64,
    /// Loop behaviour.
    #[serde(rename = "loop")]
    pub loop_mode: LoopMode,
    /// Joint names, one per column of `frames`.
    pub joints: Vec<String>,
    /// Joint positions (rad), one row per frame.
    pub frames: Vec<Vec<f64>>,
    /// Where the clip came from (free text).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
}

impl Clip {
    /// A new clip; checks it like [`Clip::validate`] does.
    pub fn new(
        name: &str,
        fps: f64,
        loop_mode: LoopMode,
        joints: Vec<String>,
        frames: Vec<Vec<f64>>,
        source: &str,
    ) -> Result<Self, MotionError> {
        let clip = Clip {
            format: CLIP_FORMAT.into(),
            version: CLIP_VERSION,
            name: name.into(),
            fps,
            loop_mode,
            joints,
            frames,
            source: source.into(),
        };
        clip.validate("<clip>")?;
        Ok(clip)
    }

    /// Reads a clip file.
    pub fn load(path: &Path) -> Result<Self, MotionError> {
        let text = crate::file::read_text(path)?;
        Self::from_json(&text, &path.display().to_string())
    }

    /// Parses clip JSON; `origin` names the source in errors.
    pub fn from_json(text: &str, origin: &str) -> Result<Self, MotionError> {
        let clip: Clip = crate::file::parse_json(text, origin)?;
        clip.validate(origin)?;
        Ok(clip)
    }

    /// Writes the clip as JSON. The file is written beside the target and renamed over it,
    /// so a failed write never destroys an existing clip.
    pub fn save(&self, path: &Path) -> Result<(), MotionError> {
        let text = serde_json::to_string(self).expect("clips serialise");
        let io = |source| crate::file::FileError::io(path, "write", source);
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tmp = path.with_file_name(format!(".{name}.partial"));
        std::fs::write(&tmp, text + "\n").map_err(io)?;
        std::fs::rename(&tmp, path).map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(e).into()
        })
    }

    /// Checks format, version, frame rate and that every frame is complete and finite.
    pub fn validate(&self, origin: &str) -> Result<(), MotionError> {
        let bad = |place: String, problem: String| MotionError::Bad {
            path: origin.into(),
            place,
            problem,
        };
        if self.format != CLIP_FORMAT {
            return Err(bad(
                "format".into(),
                format!("expected \"{CLIP_FORMAT}\", found \"{}\"", self.format),
            ));
        }
        if self.version != CLIP_VERSION {
            return Err(bad(
                "version".into(),
                format!(
                    "this build reads version {CLIP_VERSION}, found {}",
                    self.version
                ),
            ));
        }
        if !(self.fps.is_finite() && self.fps > 0.0 && self.fps <= 10_000.0) {
            return Err(bad(
                "fps".into(),
                format!("{} is not a frame rate", self.fps),
            ));
        }
        if self.frames.is_empty() {
            return Err(bad("frames".into(), "the clip has no frames".into()));
        }
        if self.joints.is_empty() {
            return Err(bad("joints".into(), "the clip names no joints".into()));
        }
        for (i, name) in self.joints.iter().enumerate() {
            if self.joints[..i].contains(name) {
                return Err(bad(
                    format!("joints[{i}]"),
                    format!("`{name}` is listed twice"),
                ));
            }
        }
        for (f, frame) in self.frames.iter().enumerate() {
            if frame.len() != self.joints.len() {
                return Err(bad(
                    format!("frame {f}"),
                    format!(
                        "has {} values but the clip names {} joints",
                        frame.len(),
                        self.joints.len()
                    ),
                ));
            }
            if let Some(c) = frame.iter().position(|v| !v.is_finite()) {
                return Err(bad(
                    format!("frame {f}, joint `{}`", self.joints[c]),
                    format!("{} is not a finite number", frame[c]),
                ));
            }
        }
        Ok(())
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// True if the clip has no frames (never, for a validated clip).
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Length in seconds: one period for a looping clip (the last frame blends into the
    /// first over one frame time), first to last frame otherwise.
    pub fn duration(&self) -> f64 {
        match self.loop_mode {
            LoopMode::Wrap => self.frames.len() as f64 / self.fps,
            LoopMode::None | LoopMode::Restart => (self.frames.len() - 1) as f64 / self.fps,
        }
    }

    /// The two frames around time `t` and the blend weight of the second.
    fn segment(&self, t: f64) -> (usize, usize, f64) {
        let n = self.frames.len();
        if n == 1 {
            return (0, 0, 0.0);
        }
        match self.loop_mode {
            LoopMode::Wrap => {
                let x = (t * self.fps).rem_euclid(n as f64);
                let i = (x.floor() as usize).min(n - 1);
                (i, (i + 1) % n, x - i as f64)
            }
            LoopMode::None => {
                let x = (t * self.fps).clamp(0.0, (n - 1) as f64);
                let i = (x.floor() as usize).min(n - 2);
                (i, i + 1, x - i as f64)
            }
            LoopMode::Restart => {
                let x = (t * self.fps).rem_euclid((n - 1) as f64);
                let i = (x.floor() as usize).min(n - 2);
                (i, i + 1, x - i as f64)
            }
        }
    }

    /// Pose at time `t` (s), written into `out`.
    pub fn pose_into(&self, t: f64, out: &mut [f64]) {
        let (i, j, w) = self.segment(t);
        for ((o, a), b) in out.iter_mut().zip(&self.frames[i]).zip(&self.frames[j]) {
            *o = a + (b - a) * w;
        }
    }

    /// The first keyframe after time `t`, written into `out`: frame ⌊t · fps⌋ + 1 (past the
    /// last frame: the first for a wrapping clip, the second for a restarting one, else the
    /// last). A time within 1e-9 frames
    /// of a keyframe counts as on it, so step times on a grid of the frame rate land where
    /// they are meant to.
    pub fn next_keyframe_into(&self, t: f64, out: &mut [f64]) {
        let n = self.frames.len();
        let i = (t * self.fps + 1e-9).floor();
        let next = match self.loop_mode {
            LoopMode::Wrap => ((i + 1.0).rem_euclid(n as f64) as usize).min(n - 1),
            LoopMode::None => (i + 1.0).clamp(0.0, (n - 1) as f64) as usize,
            LoopMode::Restart if n == 1 => 0,
            LoopMode::Restart => (i.rem_euclid((n - 1) as f64) as usize).min(n - 2) + 1,
        };
        out.copy_from_slice(&self.frames[next]);
    }

    /// Pose at time `t` (s).
    pub fn pose(&self, t: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.joints.len()];
        self.pose_into(t, &mut out);
        out
    }

    /// Velocity at time `t` (rad/s): the finite difference of the frames around `t`; zero
    /// outside a non-looping clip.
    pub fn velocity_into(&self, t: f64, out: &mut [f64]) {
        let held = self.loop_mode == LoopMode::None && (t < 0.0 || t >= self.duration());
        let (i, j, _) = self.segment(t);
        for ((o, a), b) in out.iter_mut().zip(&self.frames[i]).zip(&self.frames[j]) {
            *o = if held { 0.0 } else { (b - a) * self.fps };
        }
    }

    /// Velocity at time `t` (rad/s).
    pub fn velocity(&self, t: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.joints.len()];
        self.velocity_into(t, &mut out);
        out
    }

    /// The same motion with columns in the model's canonical DoF order, ready to drive it.
    /// Every model joint must be in the clip and every clip joint in the model.
    pub fn conform(&self, model: &Model, origin: &str) -> Result<Clip, MotionError> {
        let bad = |place: String, problem: String| MotionError::Bad {
            path: origin.into(),
            place,
            problem,
        };
        if let Some(extra) = self.joints.iter().find(|j| model.dof(j).is_err()) {
            return Err(bad(
                "joints".into(),
                format!("`{extra}` is not a joint of model `{}`", model.name),
            ));
        }
        let mut columns = Vec::with_capacity(model.ndofs());
        let mut missing = Vec::new();
        for d in model.dofs() {
            match self.joints.iter().position(|j| *j == d.name) {
                Some(c) => columns.push(c),
                None => missing.push(d.name.as_str()),
            }
        }
        if !missing.is_empty() {
            return Err(bad(
                "joints".into(),
                format!(
                    "{} joint(s) of the model are missing: {}",
                    missing.len(),
                    missing.join(", ")
                ),
            ));
        }
        let frames = self
            .frames
            .iter()
            .map(|f| columns.iter().map(|&c| f[c]).collect())
            .collect();
        Ok(Clip {
            joints: model.dof_names(),
            frames,
            ..self.clone()
        })
    }

    /// True if the columns are exactly the model's DoFs in canonical order.
    pub fn matches(&self, model: &Model) -> bool {
        self.joints.len() == model.ndofs()
            && self
                .joints
                .iter()
                .zip(model.dofs())
                .all(|(a, d)| *a == d.name)
    }
}

/// Reads a motion file of either kind: a signbot clip (`"format": "signbot-clip"`) or a
/// DeepMimic file (`"Frames"`), which is imported on the fly. Returns the clip in the model's
/// joint order and, for an import, its report.
pub fn load_any(
    model: &Model,
    path: &Path,
) -> Result<(Clip, Option<deepmimic::ImportReport>), MotionError> {
    let text = crate::file::read_text(path)?;
    let origin = path.display().to_string();
    let value: serde_json::Value = crate::file::parse_json(&text, &origin)?;
    if value.get("format").is_some() {
        let clip = Clip::from_json(&text, &origin)?.conform(model, &origin)?;
        Ok((clip, None))
    } else if value.get("Frames").is_some() {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "clip".into());
        let (clip, report) = deepmimic::import_str(model, &text, &origin, &name)?;
        Ok((clip, Some(report)))
    } else {
        Err(MotionError::Bad {
            path: origin,
            place: "top level".into(),
            problem:
                "neither a signbot clip (no \"format\") nor a DeepMimic motion (no \"Frames\")"
                    .into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn clip(loop_mode: LoopMode, frames: Vec<Vec<f64>>) -> Clip {
        let n = frames[0].len();
        Clip::new(
            "t",
            10.0,
            loop_mode,
            (0..n).map(|i| format!("j{i}")).collect(),
            frames,
            "",
        )
        .unwrap()
    }

    #[test]
    fn the_next_keyframe_is_held_until_the_clip_passes_it() {
        let frames = vec![vec![0.0], vec![1.0], vec![3.0]];
        let next = |c: &Clip, t: f64| {
            let mut out = [f64::NAN];
            c.next_keyframe_into(t, &mut out);
            out[0]
        };
        let wrap = clip(LoopMode::Wrap, frames.clone());
        // 10 fps: frame k at k/10 s. On a step grid of 1/240 s, times just short of a frame by
        // rounding still count as on it.
        for (t, want) in [
            (0.0, 1.0),
            (0.05, 1.0),
            (24.0 / 240.0, 3.0),
            (0.15, 3.0),
            (0.2, 0.0),
            (0.29, 0.0),
            (0.3, 1.0),
        ] {
            assert_eq!(next(&wrap, t), want, "wrap at {t}");
        }
        let once = clip(LoopMode::None, frames.clone());
        for (t, want) in [(-1.0, 0.0), (0.0, 1.0), (0.1, 3.0), (0.2, 3.0), (9.0, 3.0)] {
            assert_eq!(next(&once, t), want, "no loop at {t}");
        }
        // Restarting: the period is two intervals; from the last frame the next is frame 1.
        let restart = clip(LoopMode::Restart, frames);
        for (t, want) in [(0.0, 1.0), (0.1, 3.0), (0.19, 3.0), (0.2, 1.0), (0.3, 3.0)] {
            assert_eq!(next(&restart, t), want, "restart at {t}");
        }
    }

    #[test]
    fn a_restarting_clip_jumps_from_its_last_frame_to_its_first() {
        let c = clip(LoopMode::Restart, vec![vec![0.0], vec![1.0], vec![3.0]]);
        assert!((c.duration() - 0.2).abs() < 1e-12, "n − 1 intervals");
        assert!((c.pose(0.15)[0] - 2.0).abs() < 1e-9);
        assert!((c.velocity(0.15)[0] - 20.0).abs() < 1e-9);
        // Just before the period's end the pose nears the last frame; at it, the first.
        assert!((c.pose(0.2 - 1e-9)[0] - 3.0).abs() < 1e-6);
        assert!(c.pose(0.2)[0].abs() < 1e-9);
        assert!((c.pose(0.25)[0] - 0.5).abs() < 1e-9);
        assert!(
            (c.velocity(0.25)[0] - 10.0).abs() < 1e-9,
            "no seam velocity"
        );
    }

    #[test]
    fn interpolates_and_differentiates() {
        let c = clip(LoopMode::None, vec![vec![0.0], vec![1.0], vec![3.0]]);
        assert_eq!(c.duration(), 0.2);
        assert!((c.pose(0.05)[0] - 0.5).abs() < 1e-12);
        assert!((c.pose(0.15)[0] - 2.0).abs() < 1e-12);
        assert!((c.velocity(0.15)[0] - 20.0).abs() < 1e-9);
        assert_eq!(c.pose(5.0)[0], 3.0, "holds the last frame");
        assert_eq!(c.velocity(5.0)[0], 0.0);
        let w = clip(LoopMode::Wrap, vec![vec![0.0], vec![1.0], vec![3.0]]);
        assert!((w.duration() - 0.3).abs() < 1e-12);
        assert!(
            (w.pose(0.25)[0] - 1.5).abs() < 1e-9,
            "last blends into first"
        );
        assert!((w.velocity(0.25)[0] + 30.0).abs() < 1e-9);
        assert!((w.pose(0.35)[0] - w.pose(0.05)[0]).abs() < 1e-9);
    }

    proptest! {
        /// A looping clip's pose is continuous everywhere, the seam included.
        #[test]
        fn wrap_is_continuous(frames in prop::collection::vec(-3.0f64..3.0, 2..20), t in -5.0f64..5.0) {
            let c = clip(LoopMode::Wrap, frames.iter().map(|&v| vec![v]).collect());
            let h = 1e-7;
            let max_slope = frames.windows(2).map(|w| (w[1] - w[0]).abs()).fold(
                (frames[0] - frames[frames.len() - 1]).abs(), f64::max) * c.fps;
            let jump = (c.pose(t + h)[0] - c.pose(t)[0]).abs();
            prop_assert!(jump <= max_slope * h * 1.0001 + 1e-12, "jump {} at t {}", jump, t);
            // One period later the pose repeats.
            prop_assert!((c.pose(t + c.duration())[0] - c.pose(t)[0]).abs() < 1e-6);
        }

        /// Interpolation stays between the two frames it blends.
        #[test]
        fn interpolation_is_bounded(frames in prop::collection::vec(-3.0f64..3.0, 2..20), t in 0.0f64..2.0) {
            let c = clip(LoopMode::None, frames.iter().map(|&v| vec![v]).collect());
            let lo = frames.iter().cloned().fold(f64::INFINITY, f64::min);
            let hi = frames.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let p = c.pose(t)[0];
            prop_assert!(p >= lo - 1e-12 && p <= hi + 1e-12);
        }
    }

    #[test]
    fn bad_clips_name_the_place() {
        let ok = clip(LoopMode::None, vec![vec![0.0, 1.0]]);
        let text = serde_json::to_string(&ok).unwrap();
        let e = Clip::from_json(&text.replace("[0.0,1.0]", "[0.0]"), "x.json").unwrap_err();
        assert!(e.to_string().contains("x.json: frame 0"), "{e}");
        let e =
            Clip::from_json(&text.replace("\"version\":1", "\"version\":7"), "x.json").unwrap_err();
        assert!(e.to_string().contains("version"), "{e}");
        let e =
            Clip::from_json(&text.replace("\"fps\":10.0", "\"fps\":0.0"), "x.json").unwrap_err();
        assert!(e.to_string().contains("fps"), "{e}");
        let e = Clip::from_json("{\"format\": 3", "x.json").unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = Clip::from_json(
            &text.replace("\"frames\":[[0.0,1.0]]", "\"frames\":[]"),
            "x.json",
        )
        .unwrap_err();
        assert!(e.to_string().contains("no frames"), "{e}");
    }

    #[test]
    fn conform_reorders_and_reports_missing_joints() {
        let m = std::sync::Arc::new(Model::signbot());
        let mut names = m.dof_names();
        names.reverse();
        let frame: Vec<f64> = (0..names.len()).map(|i| i as f64 * 0.01).collect();
        let c = Clip::new(
            "r",
            30.0,
            LoopMode::None,
            names.clone(),
            vec![frame.clone()],
            "",
        )
        .unwrap();
        let conformed = c.conform(&m, "r").unwrap();
        assert!(conformed.matches(&m));
        let last = m.ndofs() - 1;
        assert_eq!(conformed.frames[0][last], frame[0]);
        let short = Clip::new(
            "r",
            30.0,
            LoopMode::None,
            names[1..].to_vec(),
            vec![frame[1..].to_vec()],
            "",
        )
        .unwrap();
        let e = short.conform(&m, "r.json").unwrap_err();
        assert!(e.to_string().contains(&names[0]), "{e}");
    }
}
