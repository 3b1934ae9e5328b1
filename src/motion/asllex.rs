//! ASL-LEX 2.0 entries compiled into sign files.
//!
//! ASL-LEX codes each sign's phonology per morpheme: handshape (one of 59 classes), selected
//! fingers, flexion, spread and thumb; sign type (one-handed, symmetrical, asymmetrical, ...);
//! path movement (straight, curved, circular, back and forth, Z, X, none) and whether it
//! repeats; major and minor location (forehead, chin, palm, neutral space, ...), a second
//! location when the hand moves from one to another, contact, the non-dominant hand's
//! handshape, wrist twist, and the sign's duration. It does not code palm orientation,
//! movement direction, size or plane. This compiler writes one sign file
//! ([`super::sign`]) per entry and chooses what is not coded by the rules below, listing in
//! each file (`asl_lex.chosen`) what it chose.
//!
//! Rules, for the dominant (right) hand:
//! - **Handshape**: the library's shape of ASL-LEX's class ([`super::handshape`] has all 59).
//! - **Hand point** placed at the location: the thumb tip when the thumb is the selected
//!   finger (A), the index tip for index-selected shapes (1, V, F...), the middle tip for
//!   middle-selected ones (8, open 8, D), the palm for the little finger (I, Y: the library's
//!   robots may lack it), for fists, and for the whole hand at the torso or on the other hand;
//!   the middle fingertip for the whole hand at the head (THANK-YOU's fingertips at the mouth)
//!   and on its own shoulder (RESPONSIBILITY: the palm reaches it only at the arm's limits).
//! - **Location**: ASL-LEX's minor location as the body place of [`crate::model::places`]
//!   (`CheekNose` is the cheek; `HeadAway`, `BodyAway`, `HandAway`, `ArmAway` are 15 cm in
//!   front of the head, in front of the chest, above the other hand and above the forearm;
//!   `Other` is the major location's usual place; a second location `Away`, or an `…Away`
//!   in the first one's region, is 15 cm away from the first). No contact: the point stays 4 cm in front
//!   of the place (above it on the other hand, the shoulder and the top of the head).
//! - **Palm and fingers**: at the head, fingers up, palm back for the whole hand and facing
//!   left otherwise; at the torso, palm back with the fingers left for the palm, fingers
//!   pointing back at the body otherwise; in neutral space, palm left and fingers forward; on
//!   the other hand, palm down onto it (fingers forward), or fingers down onto it.
//! - **Movement**: straight (through two points on the line: keys are joined in joint
//!   space) or curved from the location to the second location where one is coded; else a
//!   straight movement with contact is a tap (in from 4 cm, as FATHER; from above onto the
//!   shoulder, the top of the head and the other hand), other straight and
//!   curved ones move 8 cm down. Curved paths bow across their chord by a third of it, 4 cm
//!   at least (up for a level one, else forward; 6 cm up and forward between two places). Circular: a 4 cm
//!   circle in the frontal plane (the horizontal one above the other hand). Back and forth:
//!   ±4 cm sideways. Z: three 8 cm strokes, each 4 cm lower. X: two crossing diagonals.
//!   Other: a 6 cm forward stroke. None: in place, for a local movement (below); a hold; or,
//!   repeated with no local movement coded, a 1.5 cm nod.
//! - **Local movement** in place (movement `None`), made about the palm (the hand point):
//!   a flexion change takes the selected fingers to the other end of their flexion (a fully
//!   open hand closes into S; any other opens, its selected fingers straight: 5, V or 1 by
//!   how many; a thumb alone closes into S), a spread change spreads or closes them (5 and
//!   B, V and H); a wrist twist turns the palm 90° about the fingers (palm × fingers).
//!   Along a path they are not played: joined in joint space, a twist bends the path.
//! - **Repetition**: a repeated movement is played twice (a closed path from its second key,
//!   so that the hand does not stop where its first and last key meet; an open path of three
//!   keys or more, a stroke or an arc, comes back along itself between the two).
//! - **Joint limits**: every key pose keeps 3° inside each arm joint's limits
//!   (`limit_margin_deg`), so that a servo's overshoot does not drive a joint into its stop.
//! - **Timing**: the approach from rest takes 0.6 s and the return 0.6 s; the movement keys
//!   share `SignDuration(ms)` (0.8 s where it is not coded) equally, at least 0.12 s each,
//!   and a contact is held 0.1 s.
//! - **Other hand**: at rest for one-handed signs; the still base wherever the dominant
//!   hand goes to it; mirroring the dominant hand for symmetrical
//!   ones (same handshape, places on its own side, 10 cm from the midline in neutral space, 6
//!   cm at the torso and the face, 0.75 cm when the hands touch each other), in phase (ASL-LEX
//!   does not say which signs alternate); the still base for asymmetrical signs and dominance
//!   violations, in neutral space a little low and to its side, palm up (palm down when the
//!   dominant hand goes to its back, facing the midline when to its side or forearm), with
//!   its coded handshape (B for `B`, the dominant's for `DominanceViolation`).
//! - **Compounds**: the morphemes in order, each with its share of the duration.
//! - Not played: a handshape change or wrist twist along a path, and a spread change of a
//!   shape no library shape differs from by spread alone; the file says so where coded.

use super::handshape;
use super::sign::Sign;
use crate::model::places::{self, Region};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Errors reading ASL-LEX or compiling one of its entries.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AslLexError {
    /// The file could not be read.
    #[error(transparent)]
    File(#[from] crate::file::FileError),
    /// The CSV is malformed or lacks a column.
    #[error("{path}:{line}: {problem}")]
    Csv {
        /// The file.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        problem: String,
    },
    /// An entry's code is one the compiler cannot play.
    #[error("{path}:{line}: entry `{entry}`, column {column}: {problem}")]
    Entry {
        /// The file.
        path: String,
        /// 1-based line of the entry.
        line: usize,
        /// The entry's `EntryID`.
        entry: String,
        /// The column.
        column: String,
        /// What is wrong.
        problem: String,
    },
}

/// One row of `signs.csv`: column name to value, and where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Values by column name.
    pub fields: BTreeMap<String, String>,
    /// 1-based line the row starts on.
    pub line: usize,
    /// The file, for messages.
    pub path: String,
    /// Its sign name: [`sign_name`] of the entry ID, with `-2`, `-3`... on entries whose ID
    /// an earlier line already has (ASL-LEX 2.0 has four such IDs, `bite` among them).
    pub name: String,
}

/// The columns the compiler reads from every entry.
const REQUIRED: [&str; 6] = [
    "EntryID",
    "LemmaID",
    "SignFrequency(M)",
    "SignDuration(ms)",
    "Handshape.2.0",
    "SignType.2.0",
];

/// Per-morpheme columns, without the morpheme suffix and `.2.0`.
const MORPHEME_COLUMNS: [&str; 17] = [
    "Handshape",
    "SelectedFingers",
    "Flexion",
    "FlexionChange",
    "Spread",
    "SpreadChange",
    "ThumbPosition",
    "ThumbContact",
    "SignType",
    "Movement",
    "RepeatedMovement",
    "MajorLocation",
    "MinorLocation",
    "SecondMinorLocation",
    "Contact",
    "NonDominantHandshape",
    "UlnarRotation",
];

impl Entry {
    /// The value of `column` ("" when absent).
    pub fn get(&self, column: &str) -> &str {
        self.fields.get(column).map(String::as_str).unwrap_or("")
    }

    /// `EntryID`.
    pub fn id(&self) -> &str {
        self.get("EntryID")
    }

    /// The frequency rating, if it is a number.
    pub fn frequency(&self) -> Option<f64> {
        self.get("SignFrequency(M)").parse().ok()
    }

    /// Number of morphemes coded (1 when not given).
    pub fn morphemes(&self) -> usize {
        self.get("NumberOfMorphemes.2.0")
            .parse::<usize>()
            .unwrap_or(1)
            .clamp(1, 6)
    }

    /// The codes of morpheme `m` (0-based), by column name without suffix.
    pub fn morpheme(&self, m: usize) -> BTreeMap<String, String> {
        let suffix = if m == 0 {
            String::new()
        } else {
            format!("M{}", m + 1)
        };
        MORPHEME_COLUMNS
            .iter()
            .map(|c| {
                (
                    c.to_string(),
                    self.get(&format!("{c}{suffix}.2.0")).to_owned(),
                )
            })
            .collect()
    }

    /// The words the entry is named by, lowercased, each once: its ID's (`thank_you` →
    /// "thank you", `eat_1` → "eat", `this/it` → "this it", "this", "it") and its dominant
    /// translation.
    pub fn words(&self) -> Vec<String> {
        let mut out = Vec::new();
        let id = self.id();
        let stem = match id.rsplit_once('_') {
            Some((head, tail)) if tail.chars().all(|c| c.is_ascii_digit()) => head,
            _ => id,
        };
        push_word(&mut out, &stem.replace(['_', '/'], " "));
        for part in stem.split('/') {
            push_word(&mut out, &part.replace('_', " "));
        }
        for t in self.get("DominantTranslation").split([',', ';']) {
            push_word(&mut out, t);
        }
        out
    }

    /// Its other English translations (non-dominant and Sign Bank's), lowercased, not
    /// among [`Entry::words`].
    pub fn translations(&self) -> Vec<String> {
        let words = self.words();
        let mut out = Vec::new();
        for column in ["NondominantTranslation", "SignBankEnglishTranslations"] {
            for t in self.get(column).split([',', ';']) {
                if !words.contains(&t.trim().to_lowercase()) {
                    push_word(&mut out, t);
                }
            }
        }
        out
    }

    fn bad(&self, column: &str, problem: String) -> AslLexError {
        AslLexError::Entry {
            path: self.path.clone(),
            line: self.line,
            entry: self.id().to_owned(),
            column: column.to_owned(),
            problem,
        }
    }
}

/// Reads ASL-LEX's `signs.csv` (RFC 4180: quoted fields may hold commas, quotes and line
/// breaks).
pub fn read(path: &Path) -> Result<Vec<Entry>, AslLexError> {
    let text = crate::file::read_text(path)?;
    parse(&text, &path.display().to_string())
}

/// Parses CSV text of ASL-LEX's columns; `origin` names it in errors.
pub fn parse(text: &str, origin: &str) -> Result<Vec<Entry>, AslLexError> {
    let rows = csv_rows(text, origin)?;
    let mut rows = rows.into_iter();
    let Some((_, header)) = rows.next() else {
        return Err(AslLexError::Csv {
            path: origin.into(),
            line: 1,
            problem: "empty file".into(),
        });
    };
    let header: Vec<String> = header
        .into_iter()
        .map(|h| h.trim_start_matches('\u{feff}').to_owned())
        .collect();
    for column in REQUIRED {
        if !header.iter().any(|h| h == column) {
            return Err(AslLexError::Csv {
                path: origin.into(),
                line: 1,
                problem: format!("no column `{column}` (is this ASL-LEX 2.0's signs.csv?)"),
            });
        }
    }
    let mut out = Vec::new();
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    for (line, row) in rows {
        if row.len() == 1 && row[0].trim().is_empty() {
            continue;
        }
        if row.len() != header.len() {
            return Err(AslLexError::Csv {
                path: origin.into(),
                line,
                problem: format!("{} fields, the header has {}", row.len(), header.len()),
            });
        }
        let mut entry = Entry {
            fields: header.iter().cloned().zip(row).collect(),
            line,
            path: origin.into(),
            name: String::new(),
        };
        if entry.id().is_empty() {
            return Err(entry.bad("EntryID", "empty".into()));
        }
        let base = sign_name(entry.id());
        let count = seen.entry(base.clone()).or_insert(0);
        *count += 1;
        entry.name = match *count {
            1 => base,
            n => format!("{base}-{n}"),
        };
        out.push(entry);
    }
    Ok(out)
}

/// Splits CSV text into rows of fields, each with its 1-based starting line.
fn csv_rows(text: &str, origin: &str) -> Result<Vec<(usize, Vec<String>)>, AslLexError> {
    let mut rows = Vec::new();
    let (mut row, mut field) = (Vec::new(), String::new());
    let (mut line, mut start) = (1, 1);
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => quoted = false,
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => row.push(std::mem::take(&mut field)),
            (false, '\r') if chars.peek() == Some(&'\n') => {}
            (false, '\n') => {
                row.push(std::mem::take(&mut field));
                rows.push((start, std::mem::take(&mut row)));
                line += 1;
                start = line;
            }
            (_, c) => {
                if c == '\n' {
                    line += 1;
                }
                field.push(c);
            }
        }
    }
    if quoted {
        return Err(AslLexError::Csv {
            path: origin.into(),
            line: start,
            problem: "a quoted field is not closed".into(),
        });
    }
    if !field.is_empty() || !row.is_empty() {
        row.push(field);
        rows.push((start, row));
    }
    Ok(rows)
}

/// Adds a word once, lowercased; not an entry ID (`eat_1`), which some translations are.
fn push_word(out: &mut Vec<String>, t: &str) {
    let t = t.trim().to_lowercase();
    let id_like = t
        .rsplit_once('_')
        .is_some_and(|(_, n)| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()));
    if !t.is_empty() && t != "na" && !id_like && !out.contains(&t) {
        out.push(t);
    }
}

/// The entries to compile: sorted by frequency, most frequent first (ties by entry ID), at
/// least `min_frequency` when given, the first `top` when given.
pub fn select(entries: &[Entry], top: Option<usize>, min_frequency: Option<f64>) -> Vec<&Entry> {
    let mut out: Vec<&Entry> = entries
        .iter()
        .filter(|e| match (min_frequency, e.frequency()) {
            (Some(min), Some(f)) => f >= min,
            (Some(_), None) => false,
            (None, _) => true,
        })
        .collect();
    out.sort_by(|a, b| {
        let f = |e: &Entry| e.frequency().unwrap_or(f64::NEG_INFINITY);
        f(b).total_cmp(&f(a)).then_with(|| a.id().cmp(b.id()))
    });
    if let Some(n) = top {
        out.truncate(n);
    }
    out
}

/// The sign's folder name for an entry ID: lowercase, every character but letters and
/// digits turned into `_` (`this/it` → `this_it`, `I_love_you` → `i_love_you`).
pub fn sign_name(entry: &str) -> String {
    let name: String = entry
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    name.chars().take(64).collect()
}

/// A compiled entry: its sign name and sign file.
#[derive(Clone, Debug, PartialEq)]
pub struct Compiled {
    /// The sign's name (its folder).
    pub name: String,
    /// The sign file's text.
    pub toml: String,
}

/// Where a hand goes: a place of [`crate::model::places`] and an offset from it (m).
#[derive(Clone, Debug, PartialEq)]
struct Target {
    place: String,
    offset: [f64; 3],
}

/// ASL-LEX minor location → (place, its region, offset of an `…Away` location).
fn location(code: &str, major: &str) -> Option<(&'static str, Region, [f64; 3])> {
    const NONE: [f64; 3] = [0.0; 3];
    let (place, offset) = match code {
        "Neutral" => ("neutral", NONE),
        "HeadAway" => ("forehead", [0.15, 0.0, -0.03]),
        "BodyAway" => ("chest", [0.15, 0.0, 0.0]),
        "HandAway" => ("other_palm", [0.0, 0.0, 0.15]),
        "ArmAway" => ("other_forearm_back", [0.0, 0.0, 0.15]),
        "OtherAway" => ("neutral", [0.0, 0.0, 0.1]),
        "Forehead" => ("forehead", NONE),
        "Eye" => ("eye", NONE),
        "CheekNose" => ("cheek", NONE),
        "Mouth" => ("mouth", NONE),
        "UpperLip" => ("upper_lip", NONE),
        "Chin" => ("chin", NONE),
        "UnderChin" => ("under_chin", NONE),
        "Neck" => ("neck", NONE),
        "HeadTop" => ("head_top", NONE),
        "TorsoTop" => ("chest", NONE),
        "TorsoMid" => ("torso_mid", NONE),
        "TorsoBottom" => ("torso_bottom", NONE),
        "Waist" => ("waist", NONE),
        "Hips" => ("hip", NONE),
        "Clavicle" => ("clavicle", NONE),
        "Shoulder" => ("shoulder_top", NONE),
        "UpperArm" => ("other_upper_arm", NONE),
        "ElbowBack" => ("other_elbow_back", NONE),
        "ElbowFront" => ("other_elbow_front", NONE),
        "ForearmBack" => ("other_forearm_back", NONE),
        "ForearmFront" => ("other_forearm_front", NONE),
        "ForearmUlnar" => ("other_forearm_ulnar", NONE),
        "ForearmRadial" => ("other_forearm_radial", NONE),
        "WristBack" => ("other_wrist_back", NONE),
        "WristFront" => ("other_wrist_front", NONE),
        "Palm" => ("other_palm", NONE),
        "PalmBack" => ("other_palm_back", NONE),
        "Heel" => ("other_heel", NONE),
        "FingerTip" => ("other_finger_tip", NONE),
        "FingerFront" => ("other_finger_front", NONE),
        "FingerBack" => ("other_finger_back", NONE),
        "FingerRadial" => ("other_finger_radial", NONE),
        "FingerUlnar" => ("other_finger_ulnar", NONE),
        "Other" => match major {
            "Head" => ("cheek", NONE),
            "Body" => ("chest", NONE),
            "Arm" => ("other_forearm_back", NONE),
            "Hand" => ("other_palm", NONE),
            _ => ("neutral", NONE),
        },
        _ => return None,
    };
    Some((place, places::region(place), offset))
}

/// The place the compiler puts an ASL-LEX minor location at (major location `major` for
/// `Other`), and whether it is an `…Away` location (15 cm off that place).
pub fn place_of(code: &str, major: &str) -> Option<(&'static str, bool)> {
    location(code, major).map(|(place, _, off)| (place, off != [0.0; 3]))
}

/// "Away" from a place: above the other hand and above the places on top (the head's, a
/// shoulder's), in front of the body elsewhere.
fn away(place: &str, distance: f64) -> [f64; 3] {
    match (place, places::region(place)) {
        ("head_top" | "shoulder_top", _) | (_, Region::OtherArm) => [0.0, 0.0, distance],
        _ => [distance, 0.0, 0.0],
    }
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// Degrees every compiled sign's key poses keep inside the arm joints' limits.
const LIMIT_MARGIN_DEG: f64 = 3.0;

/// `a × b`.
fn cross(a: Dir, b: Dir) -> Dir {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The shape a handshape change goes to: a flexion change takes the selected fingers to the
/// other end of their flexion (a fully open hand closes into S; any other opens, its
/// selected fingers straight: 5 for three or four, V for two, 1 for one; a thumb alone
/// closes into S), a spread change spreads or closes the fingers (5 and B, V and H).
/// `None` where no library shape differs so.
fn changed_shape(c: &Codes, flexion: bool) -> Option<&'static handshape::Handshape> {
    let to = if flexion {
        let fingers = c.selected.chars().filter(|f| "imrp".contains(*f)).count();
        match (c.flexion.as_str(), fingers) {
            ("FullyOpen", _) | (_, 0) => "s",
            (_, 1) => "1",
            (_, 2) => "v",
            _ => "5",
        }
    } else {
        match c.handshape.name.to_lowercase().as_str() {
            "5" => "open_b",
            "open_b" | "b" => "5",
            "v" => "h",
            "h" => "v",
            _ => return None,
        }
    };
    handshape::find(to).filter(|h| h.name != c.handshape.name)
}

/// One key as the compiler builds it.
#[derive(Clone, Debug, Default)]
struct KeyOut {
    name: String,
    after: f64,
    hold: f64,
    right: Option<HandOut>,
    left: Option<HandOut>,
}

/// One hand's entry in a key; `None` fields are not written (the previous value holds).
#[derive(Clone, Debug, Default, PartialEq)]
struct HandOut {
    handshape: Option<String>,
    site: Option<String>,
    target: Option<Target>,
    palm: Option<Dir>,
    fingers: Option<Dir>,
}

/// A morpheme's codes, read and checked.
struct Codes<'a> {
    entry: &'a Entry,
    suffix: String,
    handshape: &'static handshape::Handshape,
    selected: String,
    flexion: String,
    sign_type: String,
    movement: String,
    repeated: bool,
    first: (&'static str, Region, [f64; 3]),
    second: Option<(&'static str, Region, [f64; 3])>,
    contact: bool,
    nondominant: String,
}

impl<'a> Codes<'a> {
    /// Reads morpheme `m`; a later morpheme's uncoded (`NA`) fields continue the one
    /// before (`prev`): ASL-LEX codes only the new handshape of a fingerspelled loan's second
    /// letter (OK: O, then K in place).
    fn read(entry: &'a Entry, m: usize, prev: Option<&Codes<'a>>) -> Result<Self, AslLexError> {
        let suffix = if m == 0 {
            ".2.0".to_owned()
        } else {
            format!("M{}.2.0", m + 1)
        };
        let col = |c: &str| format!("{c}{suffix}");
        let get = |c: &str| entry.get(&col(c)).trim().to_owned();
        let coded = |v: &str| !(v.is_empty() || v == "NA");
        if let Some(p) = prev.filter(|_| !coded(&get("MinorLocation"))) {
            let hs = get("Handshape");
            return Ok(Codes {
                handshape: if coded(&hs) {
                    handshape::find(&hs).ok_or_else(|| {
                        entry.bad(
                            &col("Handshape"),
                            format!("`{hs}` is not a handshape of the library"),
                        )
                    })?
                } else {
                    p.handshape
                },
                selected: get("SelectedFingers"),
                flexion: get("Flexion"),
                movement: "None".into(),
                repeated: false,
                second: None,
                suffix,
                sign_type: p.sign_type.clone(),
                first: p.second.unwrap_or(p.first),
                contact: p.contact,
                nondominant: p.nondominant.clone(),
                entry,
            });
        }
        let hs = get("Handshape");
        let handshape = match prev {
            Some(p) if !coded(&hs) => p.handshape,
            _ => handshape::find(&hs).ok_or_else(|| {
                entry.bad(
                    &col("Handshape"),
                    format!("`{hs}` is not a handshape of the library"),
                )
            })?,
        };
        let major = get("MajorLocation");
        let minor = get("MinorLocation");
        let first = location(&minor, &major).ok_or_else(|| {
            entry.bad(
                &col("MinorLocation"),
                format!("`{minor}` is not a location ASL-LEX codes"),
            )
        })?;
        let second_code = get("SecondMinorLocation");
        let second = match second_code.as_str() {
            "" | "NA" => None,
            // Away from the first location: ASL-LEX's `Away` always, and `HeadAway`,
            // `BodyAway`, `HandAway` when the first is on the head, body or other hand
            // (THANK-YOU: from the mouth out, not to the forehead).
            c if c == "Away"
                || (c == "HeadAway" && first.1 == Region::Head)
                || (c == "BodyAway" && first.1 == Region::Torso)
                || ((c == "HandAway" || c == "ArmAway") && first.1 == Region::OtherArm) =>
            {
                Some((first.0, first.1, add(first.2, away(first.0, 0.15))))
            }
            c => Some(location(c, &major).ok_or_else(|| {
                entry.bad(
                    &col("SecondMinorLocation"),
                    format!("`{c}` is not a location ASL-LEX codes"),
                )
            })?),
        };
        Ok(Codes {
            entry,
            handshape,
            selected: get("SelectedFingers"),
            flexion: get("Flexion"),
            sign_type: get("SignType"),
            movement: get("Movement"),
            repeated: get("RepeatedMovement") == "1",
            first,
            second,
            contact: get("Contact") == "1",
            nondominant: get("NonDominantHandshape"),
            suffix,
        })
    }

    /// The dominant hand's point placed at the location.
    fn site(&self) -> &'static str {
        let fist = self.flexion == "FullyClosed";
        match self.selected.as_str() {
            "t" => "thumb_tip",
            "p" => "palm",
            _ if fist => "palm",
            // The whole hand at the head, or on its own shoulder (which the palm reaches
            // only with the arm at its limits), touches with its fingertips.
            "imrp" | "imr" => match self.first {
                (_, Region::Head, _) | ("shoulder_top", _, _) => "middle_tip",
                _ => "palm",
            },
            "m" | "mr" | "mrp" => "middle_tip",
            _ => "index_tip",
        }
    }

    /// Palm and finger directions of the dominant hand.
    fn orientation(&self, site: &str) -> (Dir, Dir) {
        let fingertip = site.ends_with("_tip");
        match self.first.1 {
            Region::Head if site == "middle_tip" || site == "palm" => (BACK, UP),
            Region::Head => (LEFT, UP),
            Region::Torso if fingertip => (LEFT, BACK),
            Region::Torso => (BACK, LEFT),
            Region::Neutral => (LEFT, FORWARD),
            // Onto the other hand, fingers across it toward the midline: pointing forward
            // there turned the wrist to its limits in every such sign.
            Region::OtherArm if fingertip && site != "thumb_tip" => (LEFT, DOWN),
            Region::OtherArm => (DOWN, LEFT),
        }
    }

    /// Is the other hand a still base (`true`) or a mirror (`false`)? `None`: it rests.
    fn other_hand_role(&self) -> Option<bool> {
        // On the other hand, that hand is the base whatever the type: hands that meet
        // cannot both be placed on each other.
        if self.first.1 == Region::OtherArm {
            return Some(true);
        }
        match self.sign_type.as_str() {
            "OneHanded" | "" | "NA" => None,
            "SymmetricalOrAlternating" | "SymmetryViolation" => Some(false),
            _ => Some(true),
        }
    }

    /// The other hand's handshape.
    fn other_handshape(&self) -> Result<&'static handshape::Handshape, AslLexError> {
        let code = match self.nondominant.as_str() {
            // Not one of the shapes a base hand takes, or not coded: the dominant's.
            "" | "NA" | "DominanceViolation" | "SymmetryViolation" => {
                return Ok(self.handshape);
            }
            "B" => "open_b",
            "Lax" => "lax",
            other => other,
        };
        handshape::find(code).ok_or_else(|| {
            self.entry.bad(
                &format!("NonDominantHandshape{}", self.suffix),
                format!("`{code}` is not a handshape of the library"),
            )
        })
    }
}

/// Compiles one entry into a sign file.
pub fn compile(entry: &Entry) -> Result<Compiled, AslLexError> {
    let n = entry.morphemes();
    let mut codes: Vec<Codes> = Vec::with_capacity(n);
    for m in 0..n {
        let c = Codes::read(entry, m, codes.last())?;
        codes.push(c);
    }
    let duration = match entry.get("SignDuration(ms)").parse::<f64>() {
        Ok(ms) if ms.is_finite() && ms > 0.0 => ms / 1000.0,
        _ => 0.8,
    };
    let mut chosen = Vec::new();
    let mut keys: Vec<KeyOut> = Vec::new();
    let mut repeats: Vec<(String, String)> = Vec::new();
    for (m, c) in codes.iter().enumerate() {
        morpheme_keys(
            c,
            m,
            duration / n as f64,
            &mut keys,
            &mut repeats,
            &mut chosen,
        );
    }
    let name = entry.name.clone();
    let toml = write_toml(entry, &name, &keys, &repeats, &chosen, duration);
    // The file must be a sign file: parse it as every sign is parsed.
    Sign::from_toml(&toml, &format!("asl-lex {}", entry.id()))
        .map_err(|e| entry.bad("EntryID", format!("the compiled sign is invalid: {e}")))?;
    Ok(Compiled { name, toml })
}

/// Appends the keys of one morpheme (index `m`) lasting `duration` s.
fn morpheme_keys(
    c: &Codes,
    m: usize,
    duration: f64,
    keys: &mut Vec<KeyOut>,
    repeats: &mut Vec<(String, String)>,
    chosen: &mut Vec<String>,
) {
    let tag = if m == 0 {
        String::new()
    } else {
        format!("m{} ", m + 1)
    };
    let flex = |col: &str| c.entry.get(&format!("{col}{}", c.suffix)) == "1";
    let in_place = c.movement == "None";
    // A local movement in place turns or reshapes the hand about its palm, which stays put.
    let local_in_place =
        in_place && (flex("FlexionChange") || flex("SpreadChange") || flex("UlnarRotation"));
    let site = if local_in_place { "palm" } else { c.site() };
    let (palm, fingers) = c.orientation(site);
    let (place, region, away_offset) = c.first;
    chosen.push(format!(
        "{tag}hand point: {site}; palm {}, fingers {}",
        dir_words(palm),
        dir_words(fingers)
    ));
    let off = if c.contact {
        away_offset
    } else {
        add(away_offset, away(place, 0.04))
    };
    if !c.contact {
        chosen.push(format!("{tag}no contact: 4 cm off {place}"));
    }
    // The path, as offsets from the first place (or targets of their own).
    let start = Target {
        place: place.to_owned(),
        offset: off,
    };
    let second = c.second.filter(|s| s.0 != place || s.2 != away_offset);
    // The local movement in place: a handshape change and a wrist twist.
    let changed = if in_place && (flex("FlexionChange") || flex("SpreadChange")) {
        let to = changed_shape(c, flex("FlexionChange"));
        match to {
            Some(h) => chosen.push(format!(
                "{tag}handshape change: {} and {} (the other end of its selected fingers' {})",
                c.handshape.name,
                h.name,
                if flex("FlexionChange") {
                    "flexion"
                } else {
                    "spread"
                }
            )),
            None => chosen.push(format!(
                "{tag}not played: the spread change of {} (no shape of the library differs \
                 from it by spread alone)",
                c.handshape.name
            )),
        }
        to
    } else {
        None
    };
    let twist = (in_place && flex("UlnarRotation")).then(|| cross(palm, fingers));
    if !in_place && (flex("FlexionChange") || flex("SpreadChange")) {
        chosen.push(format!(
            "{tag}not played: the handshape change along the path"
        ));
    }
    if !in_place && flex("UlnarRotation") {
        chosen.push(format!("{tag}not played: the wrist twist along the path"));
    }
    if let Some(t) = twist {
        chosen.push(format!(
            "{tag}wrist twist: the palm turns from {} to {} about the fingers",
            dir_words(palm),
            dir_words(t)
        ));
    }
    let local = changed.is_some() || twist.is_some();
    let (path, what) = path(c, &start, second, region, local);
    chosen.push(format!("{tag}movement: {what}"));
    let passes = if c.repeated { 2 } else { 1 };
    // A closed path (a circle, back and forth) repeats from its second key: its first and
    // last are one place, where the hand would stop twice.
    let closed = path.len() > 2
        && path[0].place == path[path.len() - 1].place
        && (0..3).all(|i| (path[0].offset[i] - path[path.len() - 1].offset[i]).abs() < 1e-9);
    // An open path of three keys or more (a stroke, an arc) repeats by coming back the way
    // it went, as a signer does: played from its last key to its first it would return by
    // another way (an arc and its chord make a loop, read as a circle).
    let retrace = passes > 1 && !closed && path.len() > 2;
    if retrace {
        chosen.push(format!("{tag}repeated: twice, coming back along the path"));
    } else if c.repeated {
        chosen.push(format!("{tag}repeated: twice"));
    }
    let legs = path.len().saturating_sub(1).max(1);
    let moves = if retrace { 3 * legs } else { legs * passes };
    let step = (duration / moves as f64).max(0.12);
    // The other hand.
    let role = c.other_hand_role();
    let other_shape = c.other_handshape().map(|h| h.name).unwrap_or("lax");
    // The mirror image across the midline: the same place (a per-side one on the other
    // side, model::places) with the sideways offset turned round.
    let mirror = |t: &Target| -> Target {
        let mut o = t.offset;
        o[1] = -o[1];
        Target {
            place: t.place.clone(),
            offset: o,
        }
    };
    let shift_right = |t: &Target| -> Target {
        let mut t = t.clone();
        let central = places::on_midline(&t.place);
        if central && role == Some(false) {
            t.offset[1] -= match region {
                Region::Head => 0.06,
                // Palm sites 1.5 cm apart: the hands touch.
                Region::Neutral if c.contact => 0.0075,
                // Both hands on the chest, either side of its middle.
                Region::Torso => 0.06,
                _ => 0.1,
            };
        }
        t
    };
    let base = |t: &Target| -> (Target, Dir, Dir) {
        let (palm, fingers) = match t.place.as_str() {
            "other_palm_back" | "other_finger_back" | "other_wrist_back" => (DOWN, RIGHT),
            p if p.contains("radial") || p.contains("ulnar") || p.contains("forearm") => {
                (RIGHT, FORWARD)
            }
            _ => (UP, FORWARD),
        };
        (
            Target {
                place: "neutral".into(),
                offset: [-0.04, 0.1, -0.08],
            },
            palm,
            fingers,
        )
    };
    match role {
        None => {}
        Some(false) => chosen.push(format!(
            "{tag}other hand: mirrors the dominant hand, in phase"
        )),
        Some(true) => chosen.push(format!(
            "{tag}other hand: still base in neutral space, {other_shape}"
        )),
    }
    let first_key = keys.len();
    let n = path.len();
    let visits: Vec<(usize, &str)> = if retrace {
        (0..n)
            .map(|i| (i, ""))
            .chain((0..n - 1).rev().map(|i| (i, "-back")))
            .chain((1..n).map(|i| (i, "-again")))
            .collect()
    } else {
        (0..n).map(|i| (i, "")).collect()
    };
    for (i, suffix) in visits {
        let t = shift_right(&path[i]);
        // Only the first visit sets handshapes, palms and the base; they hold after it.
        let (first, second) = (i == 0 && suffix.is_empty(), i == 1 && suffix.is_empty());
        // The handshape and palm this key sets, if any: the coded ones first, the changed
        // ones of a local movement at the second (in place, the path has two keys).
        let at_change = second;
        let shape_here = match changed {
            Some(h) if at_change => Some(h.name),
            _ => first.then_some(c.handshape.name),
        };
        let palm_here = match twist {
            Some(p) if at_change => Some(p),
            _ => first.then_some(palm),
        };
        let right = HandOut {
            handshape: shape_here.map(str::to_owned),
            site: first.then(|| site.to_owned()),
            target: Some(t.clone()),
            palm: palm_here,
            fingers: palm_here.map(|_| fingers),
        };
        let left = match role {
            None if first && m > 0 => Some(HandOut {
                target: Some(Target {
                    place: "rest".into(),
                    offset: [0.0; 3],
                }),
                ..HandOut::default()
            }),
            None => None,
            Some(false) => Some(HandOut {
                handshape: shape_here.map(str::to_owned),
                site: first.then(|| site.to_owned()),
                target: Some(mirror(&t)),
                palm: palm_here.map(mirror_direction),
                fingers: palm_here.map(|_| mirror_direction(fingers)),
            }),
            Some(true) if first => {
                let (b, palm, fingers) = base(&t);
                Some(HandOut {
                    handshape: Some(other_shape.to_owned()),
                    site: Some("palm".into()),
                    target: Some(b),
                    palm: Some(palm),
                    fingers: Some(fingers),
                })
            }
            Some(true) => None,
        };
        let touching = c.contact && i == contact_index(&path, &start);
        keys.push(KeyOut {
            name: format!("{tag}{}{suffix}", i + 1).replace(' ', "-"),
            after: if first && m == 0 { 0.6 } else { step },
            hold: if touching { 0.1 } else { 0.0 },
            right: Some(right),
            left,
        });
    }
    if passes > 1 && !retrace && keys.len() > first_key + 1 {
        let from = first_key + usize::from(closed);
        repeats.push((
            keys[from].name.clone(),
            keys.last().expect("pushed").name.clone(),
        ));
    }
}

/// The index of the key in `path` where the hand touches: the start (or the tap's second).
fn contact_index(path: &[Target], start: &Target) -> usize {
    path.iter().position(|t| t == start).unwrap_or(0)
}

/// A direction in body axes (x forward, y left, z up), as sign files take them.
type Dir = [f64; 3];
const UP: Dir = [0.0, 0.0, 1.0];
const DOWN: Dir = [0.0, 0.0, -1.0];
const LEFT: Dir = [0.0, 1.0, 0.0];
const RIGHT: Dir = [0.0, -1.0, 0.0];
const FORWARD: Dir = [1.0, 0.0, 0.0];
const BACK: Dir = [-1.0, 0.0, 0.0];

fn mirror_direction(d: Dir) -> Dir {
    [d[0], -d[1], d[2]]
}

/// A direction as a sign file writes it: its name along an axis, else the vector.
fn dir_toml(d: Dir) -> String {
    let names = [
        (UP, "up"),
        (DOWN, "down"),
        (LEFT, "left"),
        (RIGHT, "right"),
        (FORWARD, "forward"),
        (BACK, "back"),
    ];
    match names.iter().find(|(v, _)| *v == d) {
        Some((_, n)) => toml_str(n),
        None => format!(
            "[{}, {}, {}]",
            toml_num(d[0]),
            toml_num(d[1]),
            toml_num(d[2])
        ),
    }
}

/// The name of a direction for the `chosen` list.
fn dir_words(d: Dir) -> String {
    dir_toml(d).trim_matches('"').to_owned()
}

/// The point a fraction `f` of the way from `a` to `b`: a place between two places
/// ([`crate::model::places`]' `A..B@F`), offsets blended.
fn between(a: &Target, b: &Target, f: f64) -> Target {
    let offset = [0, 1, 2].map(|i| a.offset[i] + (b.offset[i] - a.offset[i]) * f);
    let place = if a.place == b.place {
        a.place.clone()
    } else {
        format!("{}..{}@{}", a.place, b.place, toml_num(f))
    };
    Target { place, offset }
}

/// The path of a movement from `start`: targets in order, and what was chosen, in words.
fn path(
    c: &Codes,
    start: &Target,
    second: Option<(&'static str, Region, [f64; 3])>,
    region: Region,
    local: bool,
) -> (Vec<Target>, String) {
    let at = |d: [f64; 3]| Target {
        place: start.place.clone(),
        offset: add(start.offset, d),
    };
    let end = second.map(|(place, r, away_offset)| Target {
        place: place.to_owned(),
        offset: if c.contact && r == region && away_offset == [0.0; 3] {
            away_offset
        } else {
            add(
                away_offset,
                if r == Region::Neutral {
                    [0.0; 3]
                } else {
                    away(place, 0.02)
                },
            )
        },
    });
    // Circles and strokes lie in the frontal plane (y, z), above the other hand in the
    // horizontal one (x, y).
    let plane = |u: f64, v: f64| -> [f64; 3] {
        if region == Region::OtherArm {
            [v, u, 0.0]
        } else {
            [0.0, u, v]
        }
    };
    // A curve bows across its chord: up for a mostly level move, else forward.
    let bow_across = |d: [f64; 3]| -> [f64; 3] {
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if d[2].abs() < 0.5 * n {
            [0.0, 0.0, 0.04]
        } else {
            [0.04, 0.0, 0.0]
        }
    };
    match (c.movement.as_str(), end) {
        ("Straight", Some(e)) => (
            // Keys are joined in joint space, which bows a long move: two points on the
            // line keep it straight.
            vec![
                start.clone(),
                between(start, &e, 1.0 / 3.0),
                between(start, &e, 2.0 / 3.0),
                e.clone(),
            ],
            format!("straight to {} (coded)", e.place),
        ),
        ("Curved", Some(e)) => {
            let mid = between(start, &e, 0.5);
            let bow = if e.place == start.place {
                let (a, b) = (start.offset, e.offset);
                let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                // A third of the chord, 4 cm at least: a shallower arc reads as straight.
                let depth = (0.3 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()).max(0.04);
                bow_across(d).map(|x| x / 0.04 * depth)
            } else {
                // The chord's length and direction are the body's: 6 cm up and forward.
                [0.042, 0.0, 0.042]
            };
            (
                vec![
                    start.clone(),
                    Target {
                        offset: add(mid.offset, bow),
                        ..mid
                    },
                    e.clone(),
                ],
                format!(
                    "curved to {} (coded), bowing out by a third of its chord",
                    e.place
                ),
            )
        }
        ("Straight", None) if c.contact => {
            let off = at(away(&start.place, 0.04));
            (
                vec![off, start.clone()],
                "a tap, in from 4 cm (no second location coded)".into(),
            )
        }
        ("Straight", None) => (
            vec![start.clone(), at([0.0, 0.0, -0.08])],
            "straight 8 cm down (no second location coded)".into(),
        ),
        ("Curved", None) => (
            vec![
                start.clone(),
                at(add(bow_across([0.0, 0.0, -0.08]), [0.0, 0.0, -0.04])),
                at([0.0, 0.0, -0.08]),
            ],
            "curved 8 cm down, bowing 4 cm out (no second location coded)".into(),
        ),
        ("Circular", _) => {
            let r = 0.04;
            let mut v = Vec::new();
            for k in 0..=6 {
                let a = std::f64::consts::TAU * k as f64 / 6.0;
                v.push(at(plane(r * a.sin(), r * (a.cos() - 1.0))));
            }
            let where_ = if region == Region::OtherArm {
                "horizontal plane"
            } else {
                "frontal plane"
            };
            (v, format!("a circle of 4 cm radius in the {where_}"))
        }
        ("BackAndForth", _) => (
            vec![
                start.clone(),
                at(plane(-0.04, 0.0)),
                at(plane(0.04, 0.0)),
                start.clone(),
            ],
            "back and forth sideways, ±4 cm".into(),
        ),
        ("Z-shaped", _) => (
            vec![
                at(plane(0.04, 0.0)),
                at(plane(-0.04, 0.0)),
                at(plane(0.04, -0.04)),
                at(plane(-0.04, -0.04)),
            ],
            "a Z: three 8 cm strokes, each 4 cm lower".into(),
        ),
        ("X-shaped", _) => (
            vec![
                at(plane(0.04, 0.04)),
                at(plane(-0.04, -0.04)),
                at(plane(-0.04, 0.04)),
                at(plane(0.04, -0.04)),
            ],
            "an X: two crossing 11 cm diagonals".into(),
        ),
        // No path: the local movement in place, or, where something repeats that ASL-LEX
        // does not say (no twist or handshape change coded), a small nod, repeated.
        ("None", _) if local => (
            vec![start.clone(), start.clone()],
            "in place (the local movement)".into(),
        ),
        ("None", _) if c.repeated => (
            vec![start.clone(), at(away(&start.place, 0.015))],
            "a local movement: a 1.5 cm nod away and back (neither a wrist twist nor a \
             handshape change is coded)"
                .into(),
        ),
        ("None", _) => (vec![start.clone()], "a hold (no movement coded)".into()),
        (_, Some(e)) => (
            vec![start.clone(), e.clone()],
            format!("straight to {} (movement coded as other)", e.place),
        ),
        (_, None) => (
            vec![start.clone(), at(away(&start.place, 0.06))],
            "a 6 cm stroke away (movement coded as other)".into(),
        ),
    }
}

fn toml_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn toml_num(x: f64) -> String {
    let r = (x * 1e4).round() / 1e4;
    if r == r.trunc() {
        format!("{r:.1}")
    } else {
        format!("{r}")
    }
}

fn hand_toml(h: &HandOut) -> String {
    let mut parts = Vec::new();
    if let Some(s) = &h.handshape {
        parts.push(format!("handshape = {}", toml_str(s)));
    }
    if let Some(s) = &h.site {
        parts.push(format!("site = {}", toml_str(s)));
    }
    if let Some(t) = &h.target {
        parts.push(format!("location = {}", toml_str(&t.place)));
        if t.place != "rest" {
            parts.push(format!(
                "offset = [{}, {}, {}]",
                toml_num(t.offset[0]),
                toml_num(t.offset[1]),
                toml_num(t.offset[2])
            ));
        }
    }
    if let Some(p) = h.palm {
        parts.push(format!("palm = {}", dir_toml(p)));
    }
    if let Some(f) = h.fingers {
        parts.push(format!("fingers = {}", dir_toml(f)));
    }
    format!("{{ {} }}", parts.join(", "))
}

fn write_toml(
    entry: &Entry,
    name: &str,
    keys: &[KeyOut],
    repeats: &[(String, String)],
    chosen: &[String],
    duration: f64,
) -> String {
    let mut t = String::new();
    let gloss = name.to_uppercase().replace('_', "-");
    let _ = writeln!(
        t,
        "# {gloss}: compiled from ASL-LEX 2.0 entry `{}` (line {}) by `signbot import asl-lex`.\n\
         # CC BY-NC 4.0, see NOTICE.md. Regenerate rather than edit; a hand-written sign of the\n\
         # same name in policies/ overrides this one.",
        entry.id(),
        entry.line
    );
    let _ = writeln!(t, "gloss = {}", toml_str(&gloss));
    let codes = entry.morpheme(0);
    let _ = writeln!(
        t,
        "description = {}",
        toml_str(&format!(
            "{} handshape at {}, {} movement{}{}; {}",
            codes["Handshape"],
            codes["MinorLocation"],
            codes["Movement"].to_lowercase(),
            if codes["RepeatedMovement"] == "1" {
                ", repeated"
            } else {
                ""
            },
            if codes["Contact"] == "1" {
                ", with contact"
            } else {
                ""
            },
            codes["SignType"]
        ))
    );
    let _ = writeln!(t, "limit_margin_deg = {}", toml_num(LIMIT_MARGIN_DEG));
    for k in keys {
        let _ = writeln!(t, "\n[[key]]");
        let _ = writeln!(t, "name = {}", toml_str(&k.name));
        let _ = writeln!(t, "after = {}", toml_num(k.after));
        if k.hold > 0.0 {
            let _ = writeln!(t, "hold = {}", toml_num(k.hold));
        }
        if let Some(r) = &k.right {
            let _ = writeln!(t, "right = {}", hand_toml(r));
        }
        if let Some(l) = &k.left {
            let _ = writeln!(t, "left = {}", hand_toml(l));
        }
    }
    for (from, to) in repeats {
        let _ = writeln!(
            t,
            "\n[[repeat]]\nfrom = {}\nto = {}\ntimes = 2",
            toml_str(from),
            toml_str(to)
        );
    }
    let _ = writeln!(t, "\n[asl_lex]");
    let _ = writeln!(t, "entry = {}", toml_str(entry.id()));
    let _ = writeln!(t, "lemma = {}", toml_str(entry.get("LemmaID")));
    let list = |v: Vec<String>| v.iter().map(|s| toml_str(s)).collect::<Vec<_>>().join(", ");
    let _ = writeln!(t, "words = [{}]", list(entry.words()));
    let _ = writeln!(t, "translations = [{}]", list(entry.translations()));
    let _ = writeln!(
        t,
        "frequency = {}",
        toml_num(entry.frequency().unwrap_or(0.0))
    );
    if entry.get("SignDuration(ms)").parse::<f64>().is_ok() {
        let _ = writeln!(t, "duration_ms = {}", toml_num(duration * 1000.0));
    }
    let chosen: Vec<String> = chosen
        .iter()
        .map(|s| format!("  {},", toml_str(s)))
        .collect();
    let _ = writeln!(t, "chosen = [\n{}\n]", chosen.join("\n"));
    for m in 0..entry.morphemes() {
        let _ = writeln!(t, "\n[[asl_lex.morpheme]]");
        for (k, v) in entry.morpheme(m) {
            let _ = writeln!(t, "{k} = {}", toml_str(&v));
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "EntryID,LemmaID,DominantTranslation,SignFrequency(M),SignDuration(ms),Handshape.2.0,SignType.2.0,Movement.2.0,RepeatedMovement.2.0,MajorLocation.2.0,MinorLocation.2.0,SecondMinorLocation.2.0,Contact.2.0,NonDominantHandshape.2.0,SelectedFingers.2.0,Flexion.2.0";

    #[test]
    fn csv_fields_may_hold_commas_quotes_and_line_breaks() {
        let text = format!(
            "{HEADER}\nthank_you,thank_you,\"thanks, \"\"ty\"\"\nok\",6.5,667,open_b,OneHanded,Curved,0,Head,Mouth,HeadAway,1,NA,imrp,FullyOpen\n"
        );
        let e = parse(&text, "t.csv").unwrap();
        assert_eq!(e.len(), 1);
        assert_eq!(e[0].get("DominantTranslation"), "thanks, \"ty\"\nok");
        assert_eq!(e[0].line, 2);
        // Translations are split at commas.
        assert_eq!(e[0].words(), ["thank you", "thanks", "\"ty\"\nok"]);
    }

    #[test]
    fn bad_csv_names_the_line_and_column() {
        let e = parse("a,b\n1,2\n", "t.csv").unwrap_err().to_string();
        assert!(e.contains("t.csv:1") && e.contains("EntryID"), "{e}");
        let text = format!("{HEADER}\nx,x,,5,300,open_b\n");
        let e = parse(&text, "t.csv").unwrap_err().to_string();
        assert!(e.contains("t.csv:2") && e.contains("6 fields"), "{e}");
        let text =
            format!("{HEADER}\nx,x,,5,300,zz,OneHanded,Straight,0,Head,Chin,NA,1,NA,i,FullyOpen\n");
        let entries = parse(&text, "t.csv").unwrap();
        let e = compile(&entries[0]).unwrap_err().to_string();
        assert!(
            e.contains("t.csv:2") && e.contains("Handshape.2.0") && e.contains("`zz`"),
            "{e}"
        );
        let e = parse(&format!("{HEADER}\n\"x,"), "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("not closed"), "{e}");
    }

    #[test]
    fn names_are_sign_names_and_selection_is_by_frequency() {
        assert_eq!(sign_name("this/it"), "this_it");
        assert_eq!(sign_name("I_love_you"), "i_love_you");
        assert!(super::super::library::valid_name(&sign_name("Kool-Aid")));
        let rows = "a,a,,5.0,1,1,OneHanded,None,0,Neutral,Neutral,NA,0,NA,i,FullyOpen\n\
                    b,b,,6.0,1,1,OneHanded,None,0,Neutral,Neutral,NA,0,NA,i,FullyOpen\n\
                    c,c,,6.0,1,1,OneHanded,None,0,Neutral,Neutral,NA,0,NA,i,FullyOpen\n";
        let e = parse(&format!("{HEADER}\n{rows}"), "t.csv").unwrap();
        let ids = |v: Vec<&Entry>| v.iter().map(|e| e.id().to_owned()).collect::<Vec<_>>();
        assert_eq!(ids(select(&e, Some(2), None)), ["b", "c"]);
        assert_eq!(ids(select(&e, None, Some(5.5))), ["b", "c"]);
        assert_eq!(ids(select(&e, None, None)), ["b", "c", "a"]);
    }
}
