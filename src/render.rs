//! Pictures of a clip: the signer drawn from the front and from its right side, as an
//! animated GIF or a PNG contact sheet, so a person can check a sign by looking at it.
//!
//! A small software rasteriser: every URDF visual (box, cylinder, sphere) becomes triangles,
//! projected orthographically with a depth buffer and flat Lambert shading. A link whose
//! visuals are meshes (a robot's; meshes are not read) is drawn as primitives instead: a
//! cylinder from its origin to each child's and a ball at each joint, and the head as a ball
//! behind the face. The hands (every link from the wrist out, as the body description says)
//! are drawn orange (right) and blue (left); the face's contact points (forehead, nose,
//! mouth, chin) are red dots. The window follows the body's height.

use crate::model::{Model, Shape};
use crate::motion::Clip;
use nalgebra::{Isometry3, Point3, Vector3};
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Errors writing pictures.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The file could not be written.
    #[error("{path}: {message}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
}

/// Pixels per metre.
const SCALE: f64 = 300.0;
/// Vertical window: its height (m) and how far its top is above the forehead (m).
const Z_SPAN: f64 = 1.17;
const ABOVE_FOREHEAD: f64 = 0.17;
/// Radii (m) of the primitives drawn for links with mesh visuals: body and hand.
const BONE: f64 = 0.025;
const FINGER_BONE: f64 = 0.007;
/// Radius (m) of the head drawn behind the nose of a head with mesh visuals.
const HEAD: f64 = 0.1;
/// Front view: signer's right (−Y) on the left of the picture.
const Y_RANGE: (f64, f64) = (-0.65, 0.65);
/// Side view from the signer's right: forward (+X) to the right of the picture.
const X_RANGE: (f64, f64) = (-0.35, 0.75);
const GAP: usize = 8;
const BAR: usize = 6;

#[derive(Clone, Copy, PartialEq, Eq)]
enum Paint {
    Skin = 0,
    Right = 1,
    Left = 2,
    Marker = 3,
}

const BASE: [[f64; 3]; 4] = [
    [0.87, 0.72, 0.60],
    [0.95, 0.55, 0.20],
    [0.30, 0.55, 0.90],
    [0.85, 0.10, 0.10],
];
const LEVELS: usize = 60;
const BACKGROUND: u8 = 250;
const INK: u8 = 251;

struct Mesh {
    link: usize,
    paint: Paint,
    /// Triangles in the link frame.
    triangles: Vec<[Point3<f64>; 3]>,
}

/// Draws frames of one model.
pub struct Renderer {
    model: Arc<Model>,
    meshes: Vec<Mesh>,
    width: usize,
    height: usize,
    front_w: usize,
    /// World height (m) of the window's top edge.
    top: f64,
}

/// An indexed-colour frame.
pub struct Frame {
    /// Palette index per pixel, row by row.
    pub pixels: Vec<u8>,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
}

impl Renderer {
    /// Prepares the meshes of `model`.
    pub fn new(model: &Arc<Model>) -> Self {
        let paints = paints(model);
        let mut meshes = Vec::new();
        for (l, link) in model.links().iter().enumerate() {
            let mut triangles = Vec::new();
            for v in &link.visuals {
                for t in shape_triangles(&v.shape) {
                    triangles.push(t.map(|p| v.origin * p));
                }
            }
            // Massless links are frames (tips, markers): nothing to draw.
            if link.visuals.is_empty() && link.mass > 0.0 {
                let radius = if paints[l] == Paint::Skin {
                    BONE
                } else {
                    FINGER_BONE
                };
                triangles = bones(model, l, radius);
            }
            if !triangles.is_empty() {
                meshes.push(Mesh {
                    link: l,
                    paint: paints[l],
                    triangles,
                });
            }
        }
        let face: Vec<&crate::model::Site> = ["forehead", "nose", "mouth", "chin"]
            .iter()
            .filter_map(|m| model.location(m))
            .collect();
        for site in &face {
            let at = Isometry3::translation(site.offset.x, site.offset.y, site.offset.z);
            meshes.push(Mesh {
                link: site.link,
                paint: Paint::Marker,
                triangles: shape_triangles(&Shape::Sphere(0.008))
                    .into_iter()
                    .map(|t| t.map(|p| at * p))
                    .collect(),
            });
        }
        if let Some(nose) = model.location("nose") {
            if model.links()[nose.link].visuals.is_empty() {
                let c = nose.offset - Vector3::x() * HEAD;
                let at = Isometry3::translation(c.x, c.y, c.z);
                meshes.push(Mesh {
                    link: nose.link,
                    paint: Paint::Skin,
                    triangles: shape_triangles(&Shape::Sphere(HEAD))
                        .into_iter()
                        .map(|t| t.map(|p| at * p))
                        .collect(),
                });
            }
        }
        let poses = model.link_poses(&model.zero_pose());
        let top = match model.location("forehead") {
            Some(f) => model.site_position(f, &poses).z,
            None => poses
                .iter()
                .map(|p| p.translation.z)
                .fold(f64::MIN, f64::max),
        } + ABOVE_FOREHEAD;
        let front_w = ((Y_RANGE.1 - Y_RANGE.0) * SCALE) as usize;
        let side_w = ((X_RANGE.1 - X_RANGE.0) * SCALE) as usize;
        let height = (Z_SPAN * SCALE) as usize + BAR + 2;
        Renderer {
            model: Arc::clone(model),
            meshes,
            width: front_w + GAP + side_w,
            height,
            front_w,
            top,
        }
    }

    /// The palette: shades of each paint, then background and ink.
    pub fn palette() -> Vec<u8> {
        let mut p = Vec::with_capacity(256 * 3);
        for base in BASE {
            for i in 0..LEVELS {
                let k = 0.25 + 0.75 * i as f64 / (LEVELS - 1) as f64;
                p.extend(base.map(|c| (c * k * 255.0).round() as u8));
            }
        }
        p.resize(BACKGROUND as usize * 3, 0);
        p.extend([255, 255, 255]);
        p.extend([40, 40, 40]);
        p.resize(256 * 3, 0);
        p
    }

    /// Draws the body in pose `q`, with a progress bar at `progress` (0..1).
    pub fn draw(&self, q: &[f64], progress: f64) -> Frame {
        let (w, h) = (self.width, self.height);
        let mut pixels = vec![BACKGROUND; w * h];
        let mut depth = vec![f64::NEG_INFINITY; w * h];
        let poses = self.model.link_poses(q);
        for view in 0..2 {
            let x0 = if view == 0 { 0 } else { self.front_w + GAP };
            let vw = if view == 0 { self.front_w } else { w - x0 };
            for mesh in &self.meshes {
                let pose: Isometry3<f64> = poses[mesh.link];
                for t in &mesh.triangles {
                    let world = t.map(|p| pose * p);
                    let (s, d): ([(f64, f64); 3], [f64; 3]) = {
                        let mut s = [(0.0, 0.0); 3];
                        let mut d = [0.0; 3];
                        for (i, p) in world.iter().enumerate() {
                            let (u, z) = if view == 0 {
                                ((p.y - Y_RANGE.0) * SCALE, p.x)
                            } else {
                                ((p.x - X_RANGE.0) * SCALE, -p.y)
                            };
                            s[i] = (u, (self.top - p.z) * SCALE);
                            d[i] = z;
                        }
                        (s, d)
                    };
                    let n = (world[1] - world[0]).cross(&(world[2] - world[0]));
                    if n.norm() < 1e-12 {
                        continue;
                    }
                    let toward = if view == 0 {
                        Vector3::x()
                    } else {
                        -Vector3::y()
                    };
                    let light = 0.35 + 0.65 * (n.normalize().dot(&toward)).abs();
                    let level = ((light.clamp(0.0, 1.0)) * (LEVELS - 1) as f64).round() as usize;
                    let colour = (mesh.paint as usize * LEVELS + level) as u8;
                    fill(
                        &mut pixels,
                        &mut depth,
                        w,
                        x0,
                        vw,
                        h - BAR - 2,
                        s,
                        d,
                        colour,
                    );
                }
            }
        }
        // Progress bar under the pictures.
        let filled = (progress.clamp(0.0, 1.0) * w as f64) as usize;
        for y in h - BAR..h {
            for x in 0..filled {
                pixels[y * w + x] = INK;
            }
        }
        Frame {
            pixels,
            width: w,
            height: h,
        }
    }

    /// Writes `clip` as an animated GIF at `fps` frames per second (one pass of the clip).
    pub fn write_gif(&self, clip: &Clip, path: &Path, fps: f64) -> Result<usize, RenderError> {
        let err = write_error(path);
        let file = std::fs::File::create(path).map_err(|e| err(&e))?;
        let palette = Self::palette();
        let mut enc = gif::Encoder::new(
            BufWriter::new(file),
            self.width as u16,
            self.height as u16,
            &palette,
        )
        .map_err(|e| err(&e))?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(|e| err(&e))?;
        let duration = clip.duration();
        let n = ((duration * fps).ceil() as usize).max(1);
        let delay = (100.0 / fps).round() as u16;
        for i in 0..n {
            let t = i as f64 / fps;
            let f = self.draw(&clip.pose(t), t / duration);
            let mut frame = gif::Frame::from_indexed_pixels(
                self.width as u16,
                self.height as u16,
                f.pixels,
                None,
            );
            frame.delay = delay;
            enc.write_frame(&frame).map_err(|e| err(&e))?;
        }
        Ok(n)
    }

    /// Writes a PNG contact sheet: `count` evenly spaced moments of `clip`, `columns` per row.
    pub fn write_sheet(
        &self,
        clip: &Clip,
        path: &Path,
        count: usize,
        columns: usize,
    ) -> Result<(), RenderError> {
        let err = write_error(path);
        let count = count.max(1);
        let (columns, rows) = grid(count, columns);
        let (cw, ch) = (self.width + GAP, self.height + GAP);
        let (w, h) = (columns * cw, rows * ch);
        let mut indexed = vec![BACKGROUND; w * h];
        let duration = clip.duration();
        for i in 0..count {
            let t = duration * i as f64 / count as f64;
            let f = self.draw(&clip.pose(t), t / duration);
            let (ox, oy) = ((i % columns) * cw, (i / columns) * ch);
            blit(&mut indexed, w, ox, oy, &f);
        }
        write_png(path, w, h, &indexed).map_err(|e| err(&e))
    }
}

/// DejaVu Sans, printable ASCII and "×" (see `scripts/font-subset`): the labels here and
/// the learning curves' text.
pub static DEJAVU_SANS: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Height (px) of a label under a sheet's picture.
const LABEL: usize = 16;

impl Renderer {
    /// Writes a PNG sheet of labelled pictures, `columns` per row: each pose of `items` seen
    /// from the front at half size, its label under it.
    pub fn write_labelled_sheet(
        &self,
        items: &[(String, Vec<f64>)],
        path: &Path,
        columns: usize,
    ) -> Result<(), RenderError> {
        let err = write_error(path);
        let font = ab_glyph::FontRef::try_from_slice(DEJAVU_SANS).map_err(|e| err(&e))?;
        let (columns, rows) = grid(items.len(), columns);
        // The front panel, without the progress bar, every other pixel.
        let (tw, th) = (self.front_w / 2, (self.height - BAR - 2) / 2);
        let (cw, ch) = (tw + GAP, th + LABEL + GAP);
        let (w, h) = (columns * cw, rows * ch);
        let mut indexed = vec![BACKGROUND; w * h];
        for (i, (label, q)) in items.iter().enumerate() {
            let f = self.draw(q, 0.0);
            let (ox, oy) = ((i % columns) * cw, (i / columns) * ch);
            for y in 0..th {
                for x in 0..tw {
                    indexed[(oy + y) * w + ox + x] = f.pixels[(2 * y) * f.width + 2 * x];
                }
            }
            draw_text(&font, &mut indexed, w, ox, oy + th + 1, tw, label);
        }
        write_png(path, w, h, &indexed).map_err(|e| err(&e))
    }
}

/// Draws `text` in ink at (`x`, `y`) (its top left), 12 px high, clipped to `width`.
fn draw_text(
    font: &ab_glyph::FontRef,
    indexed: &mut [u8],
    w: usize,
    x: usize,
    y: usize,
    width: usize,
    text: &str,
) {
    use ab_glyph::{Font, ScaleFont};
    let scaled = font.as_scaled(ab_glyph::PxScale::from(12.0));
    let mut pen = 0.0_f32;
    let height = indexed.len() / w;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        let glyph = id.with_scale_and_position(12.0, ab_glyph::point(pen, scaled.ascent()));
        pen += scaled.h_advance(id);
        let Some(outline) = font.outline_glyph(glyph) else {
            continue;
        };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let (px, py) = (b.min.x as i64 + gx as i64, b.min.y as i64 + gy as i64);
            if coverage > 0.5 && px >= 0 && (px as usize) < width && py >= 0 {
                let (px, py) = (x + px as usize, y + py as usize);
                if py < height {
                    indexed[py * w + px] = INK;
                }
            }
        });
    }
}

/// Pixels per metre of a hand close-up.
const HAND_SCALE: f64 = 1400.0;
/// Side of a hand close-up (m).
const HAND_WINDOW: f64 = 0.25;

impl Renderer {
    /// A close-up of one hand seen from the front (the viewer facing the signer, the
    /// signer's right on the left of the picture), centred on the palm, with `trace` (world
    /// points, e.g. a fingertip's path) drawn as dots.
    pub fn draw_hand(&self, q: &[f64], side: &str, trace: &[Vector3<f64>]) -> Frame {
        let n = (HAND_WINDOW * HAND_SCALE) as usize;
        let (w, h) = (n, n);
        let mut pixels = vec![BACKGROUND; w * h];
        let mut depth = vec![f64::NEG_INFINITY; w * h];
        let poses = self.model.link_poses(q);
        let centre = self
            .model
            .hand(side)
            .and_then(|h| h.sites.get("palm"))
            .map(|palm| self.model.site_position(palm, &poses))
            .unwrap_or_else(Vector3::zeros);
        let project = |p: &Vector3<f64>| {
            (
                (p.y - centre.y + HAND_WINDOW / 2.0) * HAND_SCALE,
                (centre.z + HAND_WINDOW / 2.0 - p.z) * HAND_SCALE,
            )
        };
        for mesh in &self.meshes {
            let pose: Isometry3<f64> = poses[mesh.link];
            for t in &mesh.triangles {
                let world = t.map(|p| pose * p);
                let mut sc = [(0.0, 0.0); 3];
                let mut d = [0.0; 3];
                for (i, p) in world.iter().enumerate() {
                    sc[i] = project(&p.coords);
                    d[i] = p.x;
                }
                let normal = (world[1] - world[0]).cross(&(world[2] - world[0]));
                if normal.norm() < 1e-12 {
                    continue;
                }
                let light = 0.35 + 0.65 * normal.normalize().dot(&Vector3::x()).abs();
                let level = (light.clamp(0.0, 1.0) * (LEVELS - 1) as f64).round() as usize;
                let colour = (mesh.paint as usize * LEVELS + level) as u8;
                fill(&mut pixels, &mut depth, w, 0, w, h, sc, d, colour);
            }
        }
        for p in trace {
            let (x, y) = project(p);
            for dy in -2i64..=2 {
                for dx in -2i64..=2 {
                    let (px, py) = (x as i64 + dx, y as i64 + dy);
                    if px >= 0 && py >= 0 && (px as usize) < w && (py as usize) < h {
                        pixels[py as usize * w + px as usize] = INK;
                    }
                }
            }
        }
        Frame {
            pixels,
            width: w,
            height: h,
        }
    }

    /// Writes a PNG sheet of hand close-ups, one per clip, `columns` per row: the clip's
    /// middle moment, with the path of the fingertip that moves most drawn over it when it
    /// moves more than 5 cm (J and Z keep their movement on paper).
    pub fn write_hand_sheet(
        &self,
        clips: &[Clip],
        side: &str,
        path: &Path,
        columns: usize,
    ) -> Result<(), RenderError> {
        let err = write_error(path);
        let (columns, rows) = grid(clips.len(), columns);
        let n = (HAND_WINDOW * HAND_SCALE) as usize;
        let (cw, ch) = (n + GAP, n + GAP);
        let (w, h) = (columns * cw, rows * ch);
        let mut indexed = vec![BACKGROUND; w * h];
        let tips: Vec<crate::model::Site> = crate::model::FINGERS
            .iter()
            .filter_map(|f| {
                let hand = self.model.hand(side)?;
                hand.sites.get(&format!("{f}_tip")).copied()
            })
            .collect();
        for (i, clip) in clips.iter().enumerate() {
            let duration = clip.duration();
            let samples: Vec<Vec<Isometry3<f64>>> = (0..=24)
                .map(|k| {
                    self.model
                        .link_poses(&clip.pose(duration * k as f64 / 24.0))
                })
                .collect();
            let mut trace = Vec::new();
            let mut most = 0.05;
            for t in &tips {
                let path: Vec<Vector3<f64>> = samples
                    .iter()
                    .map(|p| self.model.site_position(t, p))
                    .collect();
                let span = path
                    .iter()
                    .flat_map(|a| path.iter().map(move |b| (a - b).norm()))
                    .fold(0.0, f64::max);
                if span > most {
                    most = span;
                    trace = path;
                }
            }
            let f = self.draw_hand(&clip.pose(duration / 2.0), side, &trace);
            let (ox, oy) = ((i % columns) * cw, (i / columns) * ch);
            blit(&mut indexed, w, ox, oy, &f);
        }
        write_png(path, w, h, &indexed).map_err(|e| err(&e))
    }
}

/// The error of writing `path`, from any message.
fn write_error(path: &Path) -> impl Fn(&dyn std::fmt::Display) -> RenderError + '_ {
    move |e| RenderError::Write {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// Columns and rows of a sheet of `count` pictures, at most `columns` per row.
fn grid(count: usize, columns: usize) -> (usize, usize) {
    let count = count.max(1);
    let columns = columns.clamp(1, count);
    (columns, count.div_ceil(columns))
}

/// Copies frame `f` into a sheet `w` pixels wide at (`ox`, `oy`).
fn blit(indexed: &mut [u8], w: usize, ox: usize, oy: usize, f: &Frame) {
    for y in 0..f.height {
        let row = (oy + y) * w + ox;
        indexed[row..row + f.width].copy_from_slice(&f.pixels[y * f.width..(y + 1) * f.width]);
    }
}

fn write_png(path: &Path, w: usize, h: usize, indexed: &[u8]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut enc = png::Encoder::new(BufWriter::new(file), w as u32, h as u32);
    enc.set_color(png::ColorType::Indexed);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_palette(Renderer::palette());
    let mut writer = enc.write_header().map_err(|e| e.to_string())?;
    writer
        .write_image_data(indexed)
        .map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

/// Each link's paint: from a hand's wrist link outward, that hand's colour.
fn paints(model: &Model) -> Vec<Paint> {
    let wrists: Vec<(usize, Paint)> = [("right", Paint::Right), ("left", Paint::Left)]
        .iter()
        .filter_map(|(side, paint)| Some((model.hand(side)?.sites.get("wrist")?.link, *paint)))
        .collect();
    (0..model.links().len())
        .map(|l| {
            let mut link = l;
            loop {
                if let Some((_, paint)) = wrists.iter().find(|(w, _)| *w == link) {
                    return *paint;
                }
                match model.links()[link].parent_joint {
                    Some(j) => link = model.joints()[j].parent,
                    None => return Paint::Skin,
                }
            }
        })
        .collect()
}

/// Primitives for link `l` (in its frame): a ball at its origin and a cylinder to each
/// child's origin.
fn bones(model: &Model, l: usize, radius: f64) -> Vec<[Point3<f64>; 3]> {
    let mut out = shape_triangles(&Shape::Sphere(radius * 1.2));
    for joint in model.joints().iter().filter(|j| j.parent == l) {
        let t = joint.origin.translation.vector;
        let length = t.norm();
        if length < 0.005 {
            continue;
        }
        let rotation = nalgebra::UnitQuaternion::rotation_between(&Vector3::z(), &t)
            .unwrap_or_else(|| {
                nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
        let at = Isometry3::from_parts((t / 2.0).into(), rotation);
        for tri in shape_triangles(&Shape::Cylinder { radius, length }) {
            out.push(tri.map(|p| at * p));
        }
    }
    out
}

/// Fills one projected triangle into the view starting at column `x0`, `vw` wide, `vh` high.
#[allow(clippy::too_many_arguments)]
fn fill(
    pixels: &mut [u8],
    depth: &mut [f64],
    w: usize,
    x0: usize,
    vw: usize,
    vh: usize,
    s: [(f64, f64); 3],
    d: [f64; 3],
    colour: u8,
) {
    let area = (s[1].0 - s[0].0) * (s[2].1 - s[0].1) - (s[2].0 - s[0].0) * (s[1].1 - s[0].1);
    if area.abs() < 1e-9 {
        return;
    }
    let min_x = s
        .iter()
        .map(|p| p.0)
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0) as usize;
    let max_x = (s
        .iter()
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil() as isize)
        .min(vw as isize - 1);
    let min_y = s
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min)
        .floor()
        .max(0.0) as usize;
    let max_y = (s
        .iter()
        .map(|p| p.1)
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil() as isize)
        .min(vh as isize - 1);
    if max_x < 0 || max_y < 0 {
        return;
    }
    for y in min_y..=max_y as usize {
        for x in min_x..=max_x as usize {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let w0 = ((s[1].0 - px) * (s[2].1 - py) - (s[2].0 - px) * (s[1].1 - py)) / area;
            let w1 = ((s[2].0 - px) * (s[0].1 - py) - (s[0].0 - px) * (s[2].1 - py)) / area;
            let w2 = 1.0 - w0 - w1;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let z = w0 * d[0] + w1 * d[1] + w2 * d[2];
            let i = y * w + x0 + x;
            if z > depth[i] {
                depth[i] = z;
                pixels[i] = colour;
            }
        }
    }
}

/// Triangles of a shape in its own frame.
fn shape_triangles(shape: &Shape) -> Vec<[Point3<f64>; 3]> {
    let mut out = Vec::new();
    match *shape {
        Shape::Box([sx, sy, sz]) => {
            let c = |i: usize| {
                Point3::new(
                    if i & 1 == 0 { -sx } else { sx } / 2.0,
                    if i & 2 == 0 { -sy } else { sy } / 2.0,
                    if i & 4 == 0 { -sz } else { sz } / 2.0,
                )
            };
            for quad in [
                [0, 1, 3, 2],
                [4, 5, 7, 6],
                [0, 1, 5, 4],
                [2, 3, 7, 6],
                [0, 2, 6, 4],
                [1, 3, 7, 5],
            ] {
                out.push([c(quad[0]), c(quad[1]), c(quad[2])]);
                out.push([c(quad[0]), c(quad[2]), c(quad[3])]);
            }
        }
        Shape::Cylinder { radius, length } => {
            let n = 14;
            let ring = |i: usize, z: f64| {
                let a = std::f64::consts::TAU * i as f64 / n as f64;
                Point3::new(radius * a.cos(), radius * a.sin(), z)
            };
            let (top, bottom) = (
                Point3::new(0.0, 0.0, length / 2.0),
                Point3::new(0.0, 0.0, -length / 2.0),
            );
            for i in 0..n {
                let (a0, a1) = (ring(i, length / 2.0), ring(i + 1, length / 2.0));
                let (b0, b1) = (ring(i, -length / 2.0), ring(i + 1, -length / 2.0));
                out.push([a0, a1, b1]);
                out.push([a0, b1, b0]);
                out.push([top, a0, a1]);
                out.push([bottom, b1, b0]);
            }
        }
        Shape::Sphere(r) => {
            let (nu, nv) = (14, 8);
            let p = |i: usize, j: usize| {
                let (a, b) = (
                    std::f64::consts::TAU * i as f64 / nu as f64,
                    std::f64::consts::PI * j as f64 / nv as f64,
                );
                Point3::new(r * b.sin() * a.cos(), r * b.sin() * a.sin(), r * b.cos())
            };
            for i in 0..nu {
                for j in 0..nv {
                    out.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
                    out.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::demo;

    fn count(f: &Frame, paint: Paint) -> usize {
        let lo = paint as usize * LEVELS;
        f.pixels
            .iter()
            .filter(|&&p| (p as usize) >= lo && (p as usize) < lo + LEVELS)
            .count()
    }

    #[test]
    fn draws_the_body_and_moves_the_hand() {
        let m = std::sync::Arc::new(Model::signbot());
        let r = Renderer::new(&m);
        let rest = r.draw(&m.zero_pose(), 0.0);
        assert!(count(&rest, Paint::Skin) > 20_000, "a body is drawn");
        assert!(
            count(&rest, Paint::Right) > 300 && count(&rest, Paint::Left) > 300,
            "both hands"
        );
        // Raising the right arm moves orange pixels up the picture.
        let mean_row = |f: &Frame| {
            let lo = Paint::Right as usize * LEVELS;
            let rows: Vec<usize> = (0..f.pixels.len())
                .filter(|&i| (f.pixels[i] as usize) >= lo && (f.pixels[i] as usize) < lo + LEVELS)
                .map(|i| i / f.width)
                .collect();
            rows.iter().sum::<usize>() as f64 / rows.len() as f64
        };
        let mut q = m.zero_pose();
        q[m.dof("right_shoulder_flexion_joint").unwrap()] = 2.0;
        let raised = r.draw(&q, 0.5);
        assert!(mean_row(&raised) < mean_row(&rest) - 50.0);
    }

    #[test]
    fn robots_with_mesh_visuals_are_drawn_as_primitives() {
        for body in ["gr1t2", "g1"] {
            let m = std::sync::Arc::new(Model::body(body).unwrap());
            let r = Renderer::new(&m);
            let f = r.draw(&m.zero_pose(), 0.0);
            assert!(count(&f, Paint::Skin) > 10_000, "{body}: a body is drawn");
            assert!(
                count(&f, Paint::Right) > 100 && count(&f, Paint::Left) > 100,
                "{body}: both hands"
            );
            assert!(count(&f, Paint::Marker) > 10, "{body}: the face's points");
        }
    }

    #[test]
    fn writes_a_gif_and_a_sheet() {
        let m = std::sync::Arc::new(Model::signbot());
        let r = Renderer::new(&m);
        let dir = std::env::temp_dir().join(format!("signbot-render-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let clip = demo::wave(&m);
        let n = r.write_gif(&clip, &dir.join("w.gif"), 5.0).unwrap();
        assert_eq!(n, 10);
        let gif = std::fs::read(dir.join("w.gif")).unwrap();
        assert_eq!(&gif[..6], b"GIF89a");
        r.write_sheet(&clip, &dir.join("w.png"), 4, 2).unwrap();
        let png = std::fs::read(dir.join("w.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let e = r
            .write_gif(&clip, Path::new("/nonexistent/dir/x.gif"), 5.0)
            .unwrap_err();
        assert!(e.to_string().contains("/nonexistent/dir/x.gif"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
