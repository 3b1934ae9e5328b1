//! A reader (and a v0.2 writer) for `.pose` files, the keypoint format of the `pose-format`
//! project (MediaPipe Holistic, OpenPose and similar estimators), versions 0.0, 0.1 and 0.2.
//!
//! Written from the format's description, not from pose-format's code. A file is little-endian
//! with no magic number and no padding; a string is a `u16` byte length and UTF-8 bytes. The
//! header is an `f32` version, `u16` width, height and depth, and a `u16` count of components.
//! Each component has a name, a point format (`XYZC`: one letter per value, the last being the
//! confidence), `u16` counts of points, limbs and colours, the point names, the limbs as pairs
//! of `u16` point indices and the colours as three `u16`s. The points of all components, in
//! header order, form one list of N points; every point has D = (longest format − 1)
//! coordinates. The body of v0.1 and v0.2 is fps, a frame count F and a person count P (as
//! `u16, u16, u16` in v0.1, `f32, u32, u16` in v0.2), then the coordinates as `f32[F][P][N][D]`
//! and the confidences as `f32[F][P][N]`. The v0.0 body is `u16` fps and `u16` F, then for
//! every frame a `u16` person count and, per person, an `i16` id and, per component and point,
//! that component's format values as `f32`s, confidence last.
//!
//! Decisions. Versions are compared after rounding to three decimals. Every count is checked
//! against the bytes left before anything is allocated, and bytes after the body are an error.
//! v0.1's frame count is a `u16` that longer recordings overflow, so the count is taken from
//! the bytes left when they hold a whole number of frames congruent to the field modulo 2¹⁶;
//! otherwise the field is trusted and the file reported as truncated or as having trailing
//! bytes. v0.0 stores a person count per frame: P is the largest count, slot `p` of a frame is
//! its `p`-th person record (ids are not kept), and absent people are zeros with confidence 0
//! (pose-format keeps only the first person). A v0.0 component whose format is shorter than the
//! longest gets zeros in its missing coordinates, and the padding for absent people is limited
//! to [`MAX_V00_PADDING`] values. Zero frames and zero people are valid here. Confidence 0
//! means the point was not detected.

use std::path::Path;

/// The most values (coordinates and confidences) a v0.0 body may add for absent people
/// (2²⁶, 256 MiB of `f32`): such padding costs the file 2 bytes per frame, so without a limit
/// a small hostile file could ask for gigabytes.
pub const MAX_V00_PADDING: usize = 1 << 26;

/// Why a `.pose` file could not be read or written. Every reading error names the file, the
/// byte offset and the field.
#[derive(Debug, thiserror::Error)]
pub enum PoseError {
    /// The file could not be read.
    #[error(transparent)]
    File(#[from] crate::file::FileError),
    /// The file ends inside a field.
    #[error("{origin}: byte {offset}: truncated in {field}: need {need} bytes, {left} left")]
    Truncated {
        /// The file.
        origin: String,
        /// Where the field starts.
        offset: usize,
        /// The field, e.g. `components[1].points[3]` or `body.data (frame 3 of 10)`.
        field: String,
        /// Bytes the field needs.
        need: usize,
        /// Bytes left in the file from `offset`.
        left: usize,
    },
    /// The version is none of 0.0, 0.1, 0.2.
    #[error("{origin}: byte 0: header.version: {found} is not a .pose version this reader knows (0.0, 0.1, 0.2)")]
    UnknownVersion {
        /// The file.
        origin: String,
        /// The version field.
        found: f32,
    },
    /// A field's value is unusable or inconsistent with the rest of the file.
    #[error("{origin}: byte {offset}: {field}: {problem}")]
    Invalid {
        /// The file.
        origin: String,
        /// Where the field starts.
        offset: usize,
        /// The field.
        field: String,
        /// What is wrong.
        problem: String,
    },
    /// [`PoseFile::to_bytes_v02`] was given a pose it cannot encode.
    #[error("cannot write a .pose file: {field}: {problem}")]
    Unwritable {
        /// The field of [`PoseFile`] at fault.
        field: String,
        /// What is wrong.
        problem: String,
    },
}

/// A `.pose` format version.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    /// 0.0: per-frame person counts, values interleaved with confidences.
    V0_0,
    /// 0.1: `u16` fps and frame count, then dense arrays.
    V0_1,
    /// 0.2: `f32` fps, `u32` frame count, then dense arrays (what pose-format writes).
    V0_2,
}

/// One component of the header: a named group of points (a body, a face, a hand).
#[derive(Clone, Debug, PartialEq)]
pub struct Component {
    /// Name, e.g. `RIGHT_HAND_LANDMARKS`.
    pub name: String,
    /// Point format, one letter per value, confidence last (e.g. `XYZC`).
    pub format: String,
    /// Point names.
    pub points: Vec<String>,
    /// Lines to draw, as pairs of indices into `points`.
    pub limbs: Vec<(u16, u16)>,
    /// RGB colours for drawing (their count need not match `limbs`).
    pub colors: Vec<[u16; 3]>,
}

/// A whole `.pose` file: header and dense keypoint arrays.
///
/// `data` is `frames × people × points × dims` values and `confidence` is
/// `frames × people × points`, both in that (C) order.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseFile {
    /// The version the file was read as.
    pub version: Version,
    /// Width of the video the points were estimated from (pixels).
    pub width: u16,
    /// Height of the video (pixels).
    pub height: u16,
    /// Depth (usually 0).
    pub depth: u16,
    /// Components, in file order; their points concatenated form the point list.
    pub components: Vec<Component>,
    /// Frames per second.
    pub fps: f64,
    /// Number of frames F.
    pub frames: usize,
    /// Number of people P per frame.
    pub people: usize,
    /// Number of points N, summed over components.
    pub points: usize,
    /// Coordinates per point D: the longest component format, less its confidence.
    pub dims: usize,
    /// Coordinates, F × P × N × D.
    pub data: Vec<f32>,
    /// Confidences, F × P × N; 0 means the point is missing.
    pub confidence: Vec<f32>,
}

impl PoseFile {
    /// Reads a file.
    pub fn load(path: &Path) -> Result<PoseFile, PoseError> {
        let origin = path.display().to_string();
        let bytes = crate::file::read_bytes(path)?;
        PoseFile::read(&bytes, &origin)
    }

    /// Parses a file's bytes; `origin` names it in errors.
    pub fn read(bytes: &[u8], origin: &str) -> Result<PoseFile, PoseError> {
        let mut r = Reader {
            bytes,
            pos: 0,
            origin,
        };
        let raw = r.f32(|| "header.version".into())?;
        // A float compare, not an integer cast: NaN would cast to 0.
        let milli = (raw as f64 * 1000.0).round();
        let version = if milli == 0.0 {
            Version::V0_0
        } else if milli == 100.0 {
            Version::V0_1
        } else if milli == 200.0 {
            Version::V0_2
        } else {
            return Err(PoseError::UnknownVersion {
                origin: origin.into(),
                found: raw,
            });
        };
        let width = r.u16(|| "header.width".into())?;
        let height = r.u16(|| "header.height".into())?;
        let depth = r.u16(|| "header.depth".into())?;
        let count_at = r.pos;
        let count = r.u16(|| "header.components".into())? as usize;
        if count == 0 {
            return Err(r.invalid(count_at, "header.components", "the file has no components"));
        }
        // Each component takes at least 10 bytes, which bounds the reservation.
        let mut components = Vec::with_capacity(count.min(r.left() / 10));
        for c in 0..count {
            components.push(read_component(&mut r, c)?);
        }
        let points = components.iter().map(|c| c.points.len()).sum::<usize>();
        let dims = components
            .iter()
            .map(|c| c.format.chars().count() - 1)
            .max()
            .unwrap_or(0);
        let mut pose = PoseFile {
            version,
            width,
            height,
            depth,
            components,
            fps: 0.0,
            frames: 0,
            people: 0,
            points,
            dims,
            data: Vec::new(),
            confidence: Vec::new(),
        };
        match version {
            Version::V0_0 => read_body_v00(&mut r, &mut pose)?,
            Version::V0_1 | Version::V0_2 => read_body_dense(&mut r, &mut pose)?,
        }
        if r.left() > 0 {
            return Err(r.invalid(
                r.pos,
                "end of body",
                &format!(
                    "{} bytes follow the body of {} frames × {} people × {} points",
                    r.left(),
                    pose.frames,
                    pose.people,
                    pose.points
                ),
            ));
        }
        Ok(pose)
    }

    /// The component called `name`: the index of its first point in the point list, and the
    /// component.
    pub fn component(&self, name: &str) -> Option<(usize, &Component)> {
        let mut offset = 0;
        for c in &self.components {
            if c.name == name {
                return Some((offset, c));
            }
            offset += c.points.len();
        }
        None
    }

    /// The index in the point list of point `point` of component `component`.
    pub fn point_index(&self, component: &str, point: &str) -> Option<usize> {
        let (offset, c) = self.component(component)?;
        c.points.iter().position(|p| p == point).map(|i| offset + i)
    }

    /// The `dims` coordinates of point `index` of `person` in `frame`; `None` out of range.
    pub fn point(&self, frame: usize, person: usize, index: usize) -> Option<&[f32]> {
        let i = self.flat(frame, person, index)?;
        self.data.get(i * self.dims..(i + 1) * self.dims)
    }

    /// The confidence of point `index` of `person` in `frame` (0 = missing); `None` out of
    /// range.
    pub fn confidence(&self, frame: usize, person: usize, index: usize) -> Option<f32> {
        self.confidence
            .get(self.flat(frame, person, index)?)
            .copied()
    }

    fn flat(&self, frame: usize, person: usize, index: usize) -> Option<usize> {
        (frame < self.frames && person < self.people && index < self.points)
            .then(|| (frame * self.people + person) * self.points + index)
    }

    /// Encodes the pose as a version 0.2 file (whatever `version` says), after checking that
    /// the fields are consistent and fit the format's integer widths.
    pub fn to_bytes_v02(&self) -> Result<Vec<u8>, PoseError> {
        self.check_writable()?;
        let mut out = Vec::with_capacity(64 + 4 * (self.data.len() + self.confidence.len()));
        out.extend_from_slice(&0.2f32.to_le_bytes());
        for v in [self.width, self.height, self.depth] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        // Counts fit their widths: check_writable said so.
        let u16_of = |n: usize| (n as u16).to_le_bytes();
        let string = |out: &mut Vec<u8>, s: &str| {
            out.extend_from_slice(&u16_of(s.len()));
            out.extend_from_slice(s.as_bytes());
        };
        out.extend_from_slice(&u16_of(self.components.len()));
        for c in &self.components {
            string(&mut out, &c.name);
            string(&mut out, &c.format);
            for n in [c.points.len(), c.limbs.len(), c.colors.len()] {
                out.extend_from_slice(&u16_of(n));
            }
            for p in &c.points {
                string(&mut out, p);
            }
            for &(a, b) in &c.limbs {
                out.extend_from_slice(&a.to_le_bytes());
                out.extend_from_slice(&b.to_le_bytes());
            }
            for rgb in &c.colors {
                for v in rgb {
                    out.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        out.extend_from_slice(&(self.fps as f32).to_le_bytes());
        out.extend_from_slice(&(self.frames as u32).to_le_bytes());
        out.extend_from_slice(&u16_of(self.people));
        for v in self.data.iter().chain(&self.confidence) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        Ok(out)
    }

    fn check_writable(&self) -> Result<(), PoseError> {
        let bad = |field: String, problem: String| Err(PoseError::Unwritable { field, problem });
        let too_many = |n: usize, max: usize| format!("{n} is more than the format's {max}");
        let u16max = u16::MAX as usize;
        if self.components.is_empty() || self.components.len() > u16max {
            return bad(
                "components".into(),
                format!("need 1 to {u16max}, have {}", self.components.len()),
            );
        }
        for (i, c) in self.components.iter().enumerate() {
            for (what, s) in [("name", &c.name), ("format", &c.format)] {
                if s.len() > u16max {
                    return bad(format!("components[{i}].{what}"), too_many(s.len(), u16max));
                }
            }
            if c.format.is_empty() {
                return bad(format!("components[{i}].format"), "is empty".into());
            }
            for (j, p) in c.points.iter().enumerate() {
                if p.len() > u16max {
                    return bad(
                        format!("components[{i}].points[{j}]"),
                        too_many(p.len(), u16max),
                    );
                }
            }
            for (what, n) in [
                ("points", c.points.len()),
                ("limbs", c.limbs.len()),
                ("colors", c.colors.len()),
            ] {
                if n > u16max {
                    return bad(format!("components[{i}].{what}"), too_many(n, u16max));
                }
            }
            if let Some(l) = c
                .limbs
                .iter()
                .position(|&(a, b)| a as usize >= c.points.len() || b as usize >= c.points.len())
            {
                return bad(
                    format!("components[{i}].limbs[{l}]"),
                    format!(
                        "{:?} names a point past the {} points",
                        c.limbs[l],
                        c.points.len()
                    ),
                );
            }
        }
        let points: usize = self.components.iter().map(|c| c.points.len()).sum();
        let dims = self
            .components
            .iter()
            .map(|c| c.format.chars().count() - 1)
            .max()
            .unwrap_or(0);
        if self.points != points || self.dims != dims {
            return bad(
                "points, dims".into(),
                format!(
                    "are {} and {}, the components give {points} and {dims}",
                    self.points, self.dims
                ),
            );
        }
        if self.frames > u32::MAX as usize {
            return bad("frames".into(), too_many(self.frames, u32::MAX as usize));
        }
        if self.people > u16max {
            return bad("people".into(), too_many(self.people, u16max));
        }
        let fps = self.fps as f32;
        if !(fps.is_finite() && fps >= 0.0) {
            return bad("fps".into(), format!("{} is not a frame rate", self.fps));
        }
        let n = [self.frames, self.people, self.points]
            .iter()
            .try_fold(1usize, |a, &b| a.checked_mul(b));
        let want = n.and_then(|n| Some((n.checked_mul(self.dims)?, n)));
        if want != Some((self.data.len(), self.confidence.len())) {
            return bad(
                "data, confidence".into(),
                format!(
                    "have {} and {} values, frames × people × points (× dims) = {} × {} × {} (× {})",
                    self.data.len(),
                    self.confidence.len(),
                    self.frames,
                    self.people,
                    self.points,
                    self.dims
                ),
            );
        }
        Ok(())
    }
}

/// A position in the file's bytes; every read is bounds-checked and names its field.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    origin: &'a str,
}

impl<'a> Reader<'a> {
    fn left(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn truncated(&self, offset: usize, field: String, need: usize) -> PoseError {
        PoseError::Truncated {
            origin: self.origin.into(),
            offset,
            field,
            need,
            left: self.bytes.len().saturating_sub(offset),
        }
    }

    fn invalid(&self, offset: usize, field: &str, problem: &str) -> PoseError {
        PoseError::Invalid {
            origin: self.origin.into(),
            offset,
            field: field.into(),
            problem: problem.into(),
        }
    }

    fn take(&mut self, n: usize, field: impl FnOnce() -> String) -> Result<&'a [u8], PoseError> {
        if n > self.left() {
            return Err(self.truncated(self.pos, field(), n));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(
        &mut self,
        field: impl FnOnce() -> String,
    ) -> Result<[u8; N], PoseError> {
        let mut a = [0; N];
        a.copy_from_slice(self.take(N, field)?);
        Ok(a)
    }

    fn u16(&mut self, field: impl FnOnce() -> String) -> Result<u16, PoseError> {
        self.array(field).map(u16::from_le_bytes)
    }

    fn u32(&mut self, field: impl FnOnce() -> String) -> Result<u32, PoseError> {
        self.array(field).map(u32::from_le_bytes)
    }

    fn f32(&mut self, field: impl FnOnce() -> String) -> Result<f32, PoseError> {
        self.array(field).map(f32::from_le_bytes)
    }

    fn string(&mut self, field: impl Fn() -> String) -> Result<String, PoseError> {
        let len = self.u16(|| format!("{} (length)", field()))? as usize;
        let at = self.pos;
        let bytes = self.take(len, &field)?;
        String::from_utf8(bytes.to_vec()).map_err(|e| {
            self.invalid(
                at,
                &field(),
                &format!(
                    "is not UTF-8 (bad byte at {})",
                    at + e.utf8_error().valid_up_to()
                ),
            )
        })
    }

    /// `frames` frames of `per_frame` `f32`s, checking the size before allocating.
    fn frames_f32(
        &mut self,
        frames: usize,
        per_frame: usize,
        field: &str,
    ) -> Result<Vec<f32>, PoseError> {
        let frame_bytes = per_frame.checked_mul(4);
        let total = frame_bytes.and_then(|b| b.checked_mul(frames));
        let Some(total) = total.filter(|&t| t <= self.left()) else {
            // Name the first frame that does not fit.
            let frame_bytes = frame_bytes.unwrap_or(usize::MAX);
            let k = self.left() / frame_bytes;
            return Err(self.truncated(
                self.pos + k * frame_bytes,
                format!("{field} (frame {k} of {frames})"),
                frame_bytes,
            ));
        };
        let bytes = self.take(total, || field.into())?;
        Ok(bytes
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect())
    }
}

fn read_component(r: &mut Reader, c: usize) -> Result<Component, PoseError> {
    let name = r.string(|| format!("components[{c}].name"))?;
    let format_at = r.pos;
    let format = r.string(|| format!("components[{c}].format"))?;
    if format.is_empty() {
        return Err(r.invalid(
            format_at,
            &format!("components[{c}].format"),
            "is empty: a point needs at least its confidence",
        ));
    }
    let n_points = r.u16(|| format!("components[{c}].points (count)"))? as usize;
    let n_limbs = r.u16(|| format!("components[{c}].limbs (count)"))? as usize;
    let n_colors = r.u16(|| format!("components[{c}].colors (count)"))? as usize;
    let mut points = Vec::with_capacity(n_points.min(r.left() / 2));
    for p in 0..n_points {
        points.push(r.string(|| format!("components[{c}].points[{p}]"))?);
    }
    let mut limbs = Vec::with_capacity(n_limbs.min(r.left() / 4));
    for l in 0..n_limbs {
        let at = r.pos;
        let field = || format!("components[{c}].limbs[{l}]");
        let a = r.u16(field)?;
        let b = r.u16(field)?;
        if a as usize >= n_points || b as usize >= n_points {
            return Err(r.invalid(
                at,
                &field(),
                &format!("({a}, {b}) names a point past the component's {n_points} points"),
            ));
        }
        limbs.push((a, b));
    }
    let mut colors = Vec::with_capacity(n_colors.min(r.left() / 6));
    for k in 0..n_colors {
        let field = || format!("components[{c}].colors[{k}]");
        colors.push([r.u16(field)?, r.u16(field)?, r.u16(field)?]);
    }
    Ok(Component {
        name,
        format,
        points,
        limbs,
        colors,
    })
}

/// v0.1 and v0.2: fps, frames, people, then `data` and `confidence` as dense arrays.
fn read_body_dense(r: &mut Reader, pose: &mut PoseFile) -> Result<(), PoseError> {
    let fps_at = r.pos;
    let frames_at;
    let field_frames;
    if pose.version == Version::V0_1 {
        pose.fps = r.u16(|| "body.fps".into())? as f64;
        frames_at = r.pos;
        field_frames = r.u16(|| "body.frames".into())? as usize;
    } else {
        let fps = r.f32(|| "body.fps".into())?;
        if !(fps.is_finite() && fps >= 0.0) {
            return Err(r.invalid(fps_at, "body.fps", &format!("{fps} is not a frame rate")));
        }
        pose.fps = fps as f64;
        frames_at = r.pos;
        field_frames = r.u32(|| "body.frames".into())? as usize;
    }
    pose.people = r.u16(|| "body.people".into())? as usize;
    let (p, n, d) = (pose.people, pose.points, pose.dims);
    let person_values = n.checked_mul(d + 1);
    let frame_values = person_values.and_then(|v| v.checked_mul(p));
    let Some(frame_bytes) = frame_values.and_then(|v| v.checked_mul(4)) else {
        return Err(r.invalid(
            frames_at,
            "body.people",
            &format!(
                "{p} people × {n} points × {} values do not fit in memory",
                d + 1
            ),
        ));
    };
    pose.frames = field_frames;
    if pose.version == Version::V0_1 && frame_bytes > 0 && r.left().is_multiple_of(frame_bytes) {
        // The u16 field wraps for recordings over 65535 frames.
        let fit = r.left() / frame_bytes;
        if fit % 65536 == field_frames {
            pose.frames = fit;
        }
    }
    let f = pose.frames;
    pose.data = r.frames_f32(f, p * n * d, "body.data")?;
    pose.confidence = r.frames_f32(f, p * n, "body.confidence")?;
    Ok(())
}

/// v0.0: a person count per frame and interleaved values; made dense with P = most people.
fn read_body_v00(r: &mut Reader, pose: &mut PoseFile) -> Result<(), PoseError> {
    pose.fps = r.u16(|| "body.fps".into())? as f64;
    let frames_at = r.pos;
    pose.frames = r.u16(|| "body.frames".into())? as usize;
    let (n, d) = (pose.points, pose.dims);
    let too_big = |r: &Reader, what: &str| {
        r.invalid(
            frames_at,
            "body.frames",
            &format!("{what} do not fit in memory"),
        )
    };
    // Every person record has the same size: an id, then each component's values.
    let person_values = pose.components.iter().try_fold(0usize, |sum, c| {
        sum.checked_add(c.points.len().checked_mul(c.format.chars().count())?)
    });
    let Some(person_bytes) = person_values.and_then(|v| v.checked_mul(4)?.checked_add(2)) else {
        return Err(too_big(r, "the values of one person"));
    };
    let mut records = Vec::with_capacity(pose.frames);
    for f in 0..pose.frames {
        let count = r.u16(|| format!("body.frames[{f}].people"))? as usize;
        let start = r.pos;
        let fit = r.left() / person_bytes;
        if count > fit {
            return Err(r.truncated(
                start + fit * person_bytes,
                format!("body.frames[{f}].person[{fit}]"),
                person_bytes,
            ));
        }
        r.pos += count * person_bytes;
        records.push((start, count));
    }
    pose.people = records.iter().map(|&(_, c)| c).max().unwrap_or(0);
    let point_values = n.checked_mul(d + 1);
    let present = point_values.and_then(|v| v.checked_mul(records.iter().map(|r| r.1).sum()));
    let dense = point_values.and_then(|v| v.checked_mul(pose.frames.checked_mul(pose.people)?));
    let (Some(present), Some(dense)) = (present, dense) else {
        return Err(too_big(r, "the frames"));
    };
    if dense - present > MAX_V00_PADDING {
        return Err(r.invalid(
            frames_at,
            "body.frames",
            &format!(
                "{} frames × {} people × {n} points need {} values of padding for absent \
                 people, more than the {MAX_V00_PADDING} allowed",
                pose.frames,
                pose.people,
                dense - present
            ),
        ));
    }
    // Both fit: they are at most `dense` values.
    pose.data = vec![0.0; pose.frames * pose.people * n * d];
    pose.confidence = vec![0.0; pose.frames * pose.people * n];
    let value = |at: usize| {
        let b = &r.bytes[at..at + 4];
        f32::from_le_bytes([b[0], b[1], b[2], b[3]])
    };
    for (f, &(start, count)) in records.iter().enumerate() {
        for k in 0..count {
            let mut at = start + k * person_bytes + 2;
            let mut point = (f * pose.people + k) * n;
            for c in &pose.components {
                let width = c.format.chars().count();
                for _ in 0..c.points.len() {
                    for j in 0..width - 1 {
                        pose.data[point * d + j] = value(at + 4 * j);
                    }
                    pose.confidence[point] = value(at + 4 * (width - 1));
                    at += 4 * width;
                    point += 1;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A tiny little-endian writer for hand-made files.
    #[derive(Default)]
    struct W(Vec<u8>);

    impl W {
        fn u16(&mut self, v: u16) -> &mut Self {
            self.0.extend_from_slice(&v.to_le_bytes());
            self
        }
        fn i16(&mut self, v: i16) -> &mut Self {
            self.0.extend_from_slice(&v.to_le_bytes());
            self
        }
        fn u32(&mut self, v: u32) -> &mut Self {
            self.0.extend_from_slice(&v.to_le_bytes());
            self
        }
        fn f32(&mut self, v: f32) -> &mut Self {
            self.0.extend_from_slice(&v.to_le_bytes());
            self
        }
        fn str(&mut self, s: &str) -> &mut Self {
            self.u16(s.len() as u16);
            self.0.extend_from_slice(s.as_bytes());
            self
        }
    }

    /// Header: component A (XYZC, points a0 a1, limb (0,1), one colour) and B (XYC, point b0).
    fn header(version: f32) -> W {
        let mut w = W::default();
        w.f32(version).u16(640).u16(480).u16(0).u16(2);
        w.str("A").str("XYZC").u16(2).u16(1).u16(1);
        w.str("a0").str("a1").u16(0).u16(1).u16(255).u16(0).u16(7);
        w.str("B").str("XYC").u16(1).u16(0).u16(0).str("b0");
        w
    }

    /// Value of coordinate `j` of point `i` of person `p` in frame `f`.
    fn val(f: usize, p: usize, i: usize, j: usize) -> f32 {
        (1000 * f + 100 * p + 10 * i + j) as f32 + 0.5
    }

    fn conf(f: usize, p: usize, i: usize) -> f32 {
        if (f + p + i).is_multiple_of(3) {
            0.0
        } else {
            0.25 * (i + 1) as f32
        }
    }

    /// Dense body: `frames` frames of 2 people, 3 points, 3 dims.
    fn dense(w: &mut W, frames: usize) {
        for f in 0..frames {
            for p in 0..2 {
                for i in 0..3 {
                    for j in 0..3 {
                        // B has no Z: pose-format pads it with zero.
                        w.f32(if i == 2 && j == 2 {
                            0.0
                        } else {
                            val(f, p, i, j)
                        });
                    }
                }
            }
        }
        for f in 0..frames {
            for p in 0..2 {
                for i in 0..3 {
                    w.f32(conf(f, p, i));
                }
            }
        }
    }

    fn v02(frames: usize) -> Vec<u8> {
        let mut w = header(0.2);
        w.f32(29.97).u32(frames as u32).u16(2);
        dense(&mut w, frames);
        w.0
    }

    fn v01(frames: usize) -> Vec<u8> {
        let mut w = header(0.1);
        w.u16(25).u16(frames as u16).u16(2);
        dense(&mut w, frames);
        w.0
    }

    /// v0.0 with 3 frames holding 1, 2 and 0 people.
    fn v00() -> Vec<u8> {
        let mut w = header(0.0);
        w.u16(30).u16(3);
        for (f, people) in [1, 2, 0].into_iter().enumerate() {
            w.u16(people);
            for p in 0..people as usize {
                w.i16(7 - p as i16);
                for i in 0..3 {
                    let width = if i < 2 { 3 } else { 2 };
                    for j in 0..width {
                        w.f32(val(f, p, i, j));
                    }
                    w.f32(conf(f, p, i));
                }
            }
        }
        w.0
    }

    fn check_header(pose: &PoseFile) {
        assert_eq!((pose.width, pose.height, pose.depth), (640, 480, 0));
        assert_eq!((pose.points, pose.dims), (3, 3));
        assert_eq!(pose.components.len(), 2);
        let a = &pose.components[0];
        assert_eq!((a.name.as_str(), a.format.as_str()), ("A", "XYZC"));
        assert_eq!(a.points, ["a0", "a1"]);
        assert_eq!(a.limbs, [(0, 1)]);
        assert_eq!(a.colors, [[255, 0, 7]]);
        let b = &pose.components[1];
        assert_eq!((b.name.as_str(), b.format.as_str()), ("B", "XYC"));
        assert_eq!(b.points, ["b0"]);
        assert!(b.limbs.is_empty() && b.colors.is_empty());
        assert_eq!(pose.point_index("B", "b0"), Some(2));
        assert_eq!(pose.point_index("A", "a1"), Some(1));
        assert_eq!(pose.point_index("B", "a1"), None);
        assert_eq!(
            pose.component("B").map(|(o, c)| (o, &c.name)),
            Some((2, &b.name))
        );
        assert!(pose.component("C").is_none());
    }

    fn check_dense(pose: &PoseFile, frames: usize) {
        assert_eq!((pose.frames, pose.people), (frames, 2));
        assert_eq!(pose.data.len(), frames * 2 * 3 * 3);
        for f in 0..frames {
            for p in 0..2 {
                for i in 0..3 {
                    let want: Vec<f32> = (0..3)
                        .map(|j| {
                            if i == 2 && j == 2 {
                                0.0
                            } else {
                                val(f, p, i, j)
                            }
                        })
                        .collect();
                    assert_eq!(pose.point(f, p, i), Some(&want[..]), "{f} {p} {i}");
                    assert_eq!(pose.confidence(f, p, i), Some(conf(f, p, i)));
                }
            }
        }
        assert_eq!(pose.point(frames, 0, 0), None);
        assert_eq!(pose.point(0, 2, 0), None);
        assert_eq!(pose.confidence(0, 0, 3), None);
    }

    #[test]
    fn reads_v02() {
        let pose = PoseFile::read(&v02(4), "t").unwrap();
        assert_eq!(pose.version, Version::V0_2);
        assert_eq!(pose.fps, 29.97f32 as f64);
        check_header(&pose);
        check_dense(&pose, 4);
    }

    #[test]
    fn reads_v01() {
        let pose = PoseFile::read(&v01(3), "t").unwrap();
        assert_eq!(pose.version, Version::V0_1);
        assert_eq!(pose.fps, 25.0);
        check_header(&pose);
        check_dense(&pose, 3);
    }

    #[test]
    fn v01_frame_count_wraps_at_u16() {
        // 65537 frames: the u16 field holds 1; the bytes left decide.
        let mut w = header(0.1);
        w.u16(25).u16(1).u16(1);
        let (frames, values) = (65537usize, 3 * 4);
        w.0.extend(std::iter::repeat_n(0u8, frames * values * 4));
        let pose = PoseFile::read(&w.0, "t").unwrap();
        assert_eq!(pose.frames, frames);
        // Field 2 with the same bytes is neither 65537 nor ≡ mod 2¹⁶: trailing bytes.
        w.0[header(0.1).0.len() + 2] = 2;
        let e = PoseFile::read(&w.0, "t").unwrap_err().to_string();
        assert!(e.contains("follow the body"), "{e}");
    }

    #[test]
    fn reads_v00_with_varying_people() {
        let pose = PoseFile::read(&v00(), "t").unwrap();
        assert_eq!(pose.version, Version::V0_0);
        assert_eq!(pose.fps, 30.0);
        check_header(&pose);
        assert_eq!((pose.frames, pose.people), (3, 2));
        let present = |f: usize, p: usize| p < [1, 2, 0][f];
        for f in 0..3 {
            for p in 0..2 {
                for i in 0..3 {
                    let want: Vec<f32> = (0..3)
                        .map(|j| {
                            if !present(f, p) || (i == 2 && j == 2) {
                                0.0
                            } else {
                                val(f, p, i, j)
                            }
                        })
                        .collect();
                    assert_eq!(pose.point(f, p, i), Some(&want[..]), "{f} {p} {i}");
                    let c = if present(f, p) { conf(f, p, i) } else { 0.0 };
                    assert_eq!(pose.confidence(f, p, i), Some(c));
                }
            }
        }
    }

    #[test]
    fn zero_frames_and_zero_people_parse() {
        let mut w = header(0.2);
        w.f32(25.0).u32(0).u16(2);
        let pose = PoseFile::read(&w.0, "t").unwrap();
        assert_eq!((pose.frames, pose.people, pose.data.len()), (0, 2, 0));
        // No people: any frame count costs no bytes.
        let mut w = header(0.2);
        w.f32(25.0).u32(u32::MAX).u16(0);
        let pose = PoseFile::read(&w.0, "t").unwrap();
        assert_eq!((pose.frames, pose.people), (u32::MAX as usize, 0));
        assert!(pose.data.is_empty() && pose.confidence.is_empty());
        assert_eq!(pose.point(0, 0, 0), None);
        let mut w = header(0.1);
        w.u16(25).u16(5).u16(0);
        assert_eq!(PoseFile::read(&w.0, "t").unwrap().frames, 5);
        let mut w = header(0.0);
        w.u16(25).u16(2).u16(0).u16(0);
        let pose = PoseFile::read(&w.0, "t").unwrap();
        assert_eq!((pose.frames, pose.people), (2, 0));
    }

    #[test]
    fn every_truncation_is_an_error_naming_the_byte() {
        for (name, file) in [("v0.0", v00()), ("v0.1", v01(2)), ("v0.2", v02(2))] {
            for len in 0..file.len() {
                let e = PoseFile::read(&file[..len], "cut.pose")
                    .expect_err(&format!("{name} cut at {len} parsed"));
                let msg = e.to_string();
                assert!(msg.starts_with("cut.pose: byte "), "{name} at {len}: {msg}");
                match e {
                    PoseError::Truncated {
                        offset, left, need, ..
                    } => {
                        assert!(
                            offset <= len && left == len - offset && need > left,
                            "{msg}"
                        );
                    }
                    // Even v0.1, whose frame count may come from the bytes left: a cut
                    // body never holds 2 frames modulo 2¹⁶, so the field is trusted.
                    other => panic!("{name} at {len}: {other}"),
                }
            }
        }
    }

    #[test]
    fn truncation_names_the_field() {
        let file = v02(2);
        let body = header(0.2).0.len() + 10;
        let msg = |len: usize| {
            PoseFile::read(&file[..len], "x.pose")
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            msg(3),
            "x.pose: byte 0: truncated in header.version: need 4 bytes, 3 left"
        );
        assert_eq!(
            msg(13),
            "x.pose: byte 12: truncated in components[0].name (length): need 2 bytes, 1 left"
        );
        assert!(
            msg(18).contains("byte 17: truncated in components[0].format: need 4 bytes, 1 left")
        );
        // Frame 1 of the data starts 2 × 3 × 3 × 4 bytes into it.
        let m = msg(body + 72 + 5);
        assert_eq!(
            m,
            format!(
                "x.pose: byte {}: truncated in body.data (frame 1 of 2): need 72 bytes, 5 left",
                body + 72
            )
        );
        assert!(msg(body + 144 + 30).contains("body.confidence (frame 1 of 2)"));
        // v0.0: the last frame's count, then the second person of frame 1.
        let cut = |n: usize| {
            let f = v00();
            PoseFile::read(&f[..f.len() - n], "x.pose")
                .unwrap_err()
                .to_string()
        };
        assert!(
            cut(1).contains("truncated in body.frames[2].people"),
            "{}",
            cut(1)
        );
        assert!(
            cut(3).contains("truncated in body.frames[1].person[1]"),
            "{}",
            cut(3)
        );
    }

    #[test]
    fn trailing_bytes_are_an_error() {
        for mut file in [v00(), v01(2), v02(2)] {
            let end = file.len();
            file.push(0);
            let e = PoseFile::read(&file, "t").unwrap_err().to_string();
            assert!(
                e.contains(&format!("byte {end}: end of body: 1 bytes follow")),
                "{e}"
            );
        }
        // v0.1 with half a frame more than a whole number: the field is trusted.
        let mut file = v01(2);
        file.extend_from_slice(&[0; 36]);
        let e = PoseFile::read(&file, "t").unwrap_err().to_string();
        assert!(e.contains("36 bytes follow the body of 2 frames"), "{e}");
    }

    #[test]
    fn unknown_versions_are_refused() {
        for v in [0.3, 1.0, -0.1, f32::NAN, f32::INFINITY, 0.15] {
            let mut file = v02(1);
            file[..4].copy_from_slice(&v.to_le_bytes());
            let e = PoseFile::read(&file, "v.pose").unwrap_err();
            assert!(matches!(e, PoseError::UnknownVersion { .. }), "{v}: {e}");
            assert!(
                e.to_string().starts_with("v.pose: byte 0: header.version"),
                "{e}"
            );
        }
        // Within 3 decimals of 0.2 reads as 0.2.
        let mut file = v02(1);
        file[..4].copy_from_slice(&0.2004f32.to_le_bytes());
        assert_eq!(PoseFile::read(&file, "t").unwrap().version, Version::V0_2);
    }

    #[test]
    fn inconsistent_headers_are_refused() {
        let limb_at = 4 + 6 + 2 + 3 + 6 + 6 + 4 + 4;
        let mut file = v02(1);
        assert_eq!(&file[limb_at..limb_at + 4], &[0, 0, 1, 0]);
        file[limb_at + 2] = 2;
        let e = PoseFile::read(&file, "l.pose").unwrap_err().to_string();
        assert_eq!(
            e,
            format!("l.pose: byte {limb_at}: components[0].limbs[0]: (0, 2) names a point past the component's 2 points")
        );

        let mut w = W::default();
        w.f32(0.2).u16(1).u16(1).u16(0).u16(0);
        let e = PoseFile::read(&w.0, "z.pose").unwrap_err().to_string();
        assert!(
            e.contains("byte 10: header.components: the file has no components"),
            "{e}"
        );

        let mut w = W::default();
        w.f32(0.2).u16(1).u16(1).u16(0).u16(1).str("A").str("");
        let e = PoseFile::read(&w.0, "f.pose").unwrap_err().to_string();
        assert!(e.contains("byte 15: components[0].format: is empty"), "{e}");

        let mut w = W::default();
        w.f32(0.2).u16(1).u16(1).u16(0).u16(1).u16(2);
        w.0.extend_from_slice(&[0xC3, 0x28]);
        let e = PoseFile::read(&w.0, "u.pose").unwrap_err().to_string();
        assert!(
            e.contains("byte 14: components[0].name: is not UTF-8 (bad byte at 14)"),
            "{e}"
        );

        let mut file = v02(1);
        let fps_at = header(0.2).0.len();
        file[fps_at..fps_at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let e = PoseFile::read(&file, "n.pose").unwrap_err().to_string();
        assert!(
            e.contains(&format!("byte {fps_at}: body.fps: NaN is not a frame rate")),
            "{e}"
        );
    }

    #[test]
    fn hostile_counts_fail_without_allocating() {
        // 2³² − 1 frames of 65535 people: about 9 PB if trusted.
        let mut w = header(0.2);
        w.f32(25.0).u32(u32::MAX).u16(u16::MAX);
        w.0.extend_from_slice(&[0; 100]);
        let e = PoseFile::read(&w.0, "h.pose").unwrap_err().to_string();
        assert!(
            e.contains("truncated in body.data (frame 0 of 4294967295)"),
            "{e}"
        );

        // 65535 points named in a 30-byte file.
        let mut w = W::default();
        w.f32(0.2)
            .u16(1)
            .u16(1)
            .u16(0)
            .u16(1)
            .str("A")
            .str("XYC")
            .u16(u16::MAX)
            .u16(0)
            .u16(0);
        let e = PoseFile::read(&w.0, "h.pose").unwrap_err().to_string();
        assert!(
            e.contains("truncated in components[0].points[0] (length)"),
            "{e}"
        );

        // v0.0: one person in the first of 65535 frames, none in the rest, 2000 points:
        // 524 M values, almost all padding.
        let mut w = W::default();
        w.f32(0.0)
            .u16(1)
            .u16(1)
            .u16(0)
            .u16(1)
            .str("A")
            .str("XYZC")
            .u16(2000)
            .u16(0)
            .u16(0);
        for _ in 0..2000 {
            w.str("");
        }
        w.u16(30).u16(u16::MAX).u16(1).i16(0);
        w.0.extend(std::iter::repeat_n(0u8, 2000 * 16));
        w.0.extend(std::iter::repeat_n(0u8, 2 * (u16::MAX as usize - 1)));
        let e = PoseFile::read(&w.0, "h.pose").unwrap_err().to_string();
        assert!(e.contains("values of padding for absent people"), "{e}");
    }

    #[test]
    fn writer_round_trips() {
        let pose = PoseFile::read(&v02(3), "t").unwrap();
        let bytes = pose.to_bytes_v02().unwrap();
        assert_eq!(bytes, v02(3), "a v0.2 file is rewritten byte for byte");
        // v0.0 and v0.1 come back as v0.2 with the same values.
        for file in [v00(), v01(2)] {
            let old = PoseFile::read(&file, "t").unwrap();
            let new = PoseFile::read(&old.to_bytes_v02().unwrap(), "t").unwrap();
            assert_eq!(new.version, Version::V0_2);
            assert_eq!(
                PoseFile {
                    version: old.version,
                    ..new
                },
                old
            );
        }
    }

    #[test]
    fn writer_refuses_inconsistent_poses() {
        let pose = PoseFile::read(&v02(1), "t").unwrap();
        let e = |p: PoseFile| p.to_bytes_v02().unwrap_err().to_string();
        let mut p = pose.clone();
        p.data.pop();
        assert!(e(p).contains("data, confidence: have 17 and 6 values"));
        let mut p = pose.clone();
        p.components[1].format = "XYZWC".into();
        assert!(e(p).contains("points, dims: are 3 and 3, the components give 3 and 4"));
        let mut p = pose.clone();
        p.components[0].limbs.push((0, 2));
        assert!(e(p).contains("components[0].limbs[1]"));
        let mut p = pose.clone();
        p.fps = f64::NAN;
        assert!(e(p).contains("fps: NaN is not a frame rate"));
        let mut p = pose;
        p.people = 70000;
        assert!(e(p).contains("people: 70000 is more than the format's 65535"));
    }

    proptest! {
        /// Random bytes behind a valid version never panic.
        #[test]
        fn random_bytes_never_panic(version in 0u8..3, tail in prop::collection::vec(any::<u8>(), 0..200)) {
            let mut file = (version as f32 / 10.0).to_le_bytes().to_vec();
            file.extend(tail);
            let _ = PoseFile::read(&file, "r");
        }

        /// A valid file with a few bytes changed either fails or yields consistent arrays.
        #[test]
        fn damaged_files_never_panic(
            which in 0usize..3,
            edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        ) {
            let mut file = [v00(), v01(2), v02(2)][which].clone();
            for (at, byte) in edits {
                let i = at.index(file.len());
                file[i] = byte;
            }
            if let Ok(p) = PoseFile::read(&file, "r") {
                prop_assert_eq!(p.data.len(), p.frames * p.people * p.points * p.dims);
                prop_assert_eq!(p.confidence.len(), p.frames * p.people * p.points);
            }
        }
    }
}
