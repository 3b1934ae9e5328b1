//! A minimal reader for Python pickles of the kind FrankMocap writes with `--save_pred_pkl`:
//! dicts (plain or `collections.OrderedDict`), lists, tuples, numbers, strings, bytes, and numpy
//! arrays (`numpy.core.multiarray._reconstruct` plus its state, or protocol 5's
//! `numpy.core.numeric._frombuffer`; `numpy._core` for numpy 2). Protocols 2 to 5.
//!
//! It executes no code: globals are only recognised by name, anything else becomes an opaque
//! value that the importer does not use.

use std::collections::HashMap;

/// A decoded Python value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// `None`.
    None,
    /// `True`/`False`.
    Bool(bool),
    /// An int.
    Int(i64),
    /// A float.
    Float(f64),
    /// A str.
    Str(String),
    /// bytes or bytearray.
    Bytes(Vec<u8>),
    /// A list.
    List(Vec<Value>),
    /// A tuple.
    Tuple(Vec<Value>),
    /// A dict or OrderedDict, in insertion order.
    Dict(Vec<(Value, Value)>),
    /// A numpy array, converted to f64.
    Array {
        /// Shape.
        shape: Vec<usize>,
        /// Values in C order.
        data: Vec<f64>,
    },
    /// A numpy dtype (its type code, e.g. `f4`, and whether big-endian).
    Dtype(String, bool),
    /// A global that is not understood (module, name).
    Global(String, String),
    /// The result of calling something not understood.
    Opaque(String),
}

impl Value {
    /// The entry `key` of a dict with string keys.
    pub fn get(&self, key: &str) -> Option<&Value> {
        match self {
            Value::Dict(items) => items
                .iter()
                .find(|(k, _)| matches!(k, Value::Str(s) if s == key))
                .map(|(_, v)| v),
            _ => None,
        }
    }

    /// A short name of the value's type, for error messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Value::None => "None",
            Value::Bool(_) => "bool",
            Value::Int(_) => "int",
            Value::Float(_) => "float",
            Value::Str(_) => "str",
            Value::Bytes(_) => "bytes",
            Value::List(_) => "list",
            Value::Tuple(_) => "tuple",
            Value::Dict(_) => "dict",
            Value::Array { .. } => "numpy array",
            Value::Dtype(..) => "dtype",
            Value::Global(..) => "global",
            Value::Opaque(_) => "object",
        }
    }
}

/// Why a pickle could not be read.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("byte {offset}: {problem}")]
pub struct PickleError {
    /// Where in the file.
    pub offset: usize,
    /// What went wrong.
    pub problem: String,
}

#[derive(Clone, Debug)]
enum Item {
    Mark,
    V(Value),
}

/// A pending numpy array: from `_reconstruct`, filled by `BUILD`.
const ARRAY_PENDING: &str = "numpy.ndarray (unfilled)";

/// Decodes a pickle.
pub fn parse(bytes: &[u8]) -> Result<Value, PickleError> {
    let mut m = Machine {
        r: Reader { b: bytes, pos: 0 },
        stack: Vec::new(),
        memo: HashMap::new(),
    };
    loop {
        let at = m.r.pos;
        let op = m.r.u8()?;
        if let Some(v) = m.step(op, at)? {
            return Ok(v);
        }
    }
}

/// Makes errors located at the opcode read at `at`.
fn fail(at: usize) -> impl Fn(String) -> PickleError {
    move |problem| PickleError {
        offset: at,
        problem,
    }
}

/// The pickle machine's state: the input, the stack and the memo.
struct Machine<'a> {
    r: Reader<'a>,
    stack: Vec<Item>,
    memo: HashMap<usize, Value>,
}

impl Machine<'_> {
    /// Runs the opcode `op` read at `at`; the decoded value once it is STOP.
    fn step(&mut self, op: u8, at: usize) -> Result<Option<Value>, PickleError> {
        match op {
            0x80 | 0x95 | b'.' => return self.control(op, at),
            b'(' | b'}' | b']' | b')' | 0x8f | b't' | b'l' | b'd' | 0x85..=0x87 => {
                self.collection(op, at)?
            }
            b'J' | b'K' | b'M' | 0x8a | b'G' | b'N' | 0x88 | 0x89 => self.scalar(op, at)?,
            0x8c | b'X' | 0x8d | b'U' | b'T' | b'C' | b'B' | 0x8e | 0x96 => self.text(op)?,
            0x94 | b'q' | b'r' | b'h' | b'j' => self.memo_op(op, at)?,
            b'c' | 0x93 | b'R' | 0x81 | b'b' => self.object(op, at)?,
            b's' | b'u' | b'a' | b'e' | 0x90 => self.update(op, at)?,
            other => {
                return Err(fail(at)(format!(
                    "pickle opcode 0x{other:02x} is not supported"
                )))
            }
        }
        Ok(None)
    }

    /// PROTO, FRAME and STOP: checks the protocol, skips frame lengths, ends with the result.
    fn control(&mut self, op: u8, at: usize) -> Result<Option<Value>, PickleError> {
        match op {
            0x80 => {
                let proto = self.r.u8()?;
                if !(2..=5).contains(&proto) {
                    return Err(fail(at)(format!(
                        "pickle protocol {proto} is not supported (2 to 5 are)"
                    )));
                }
            }
            0x95 => {
                self.r.take(8)?; // FRAME: length only.
            }
            b'.' => {
                return match self.stack.pop() {
                    Some(Item::V(v)) => Ok(Some(v)),
                    _ => Err(fail(at)("STOP with nothing on the stack".into())),
                }
            }
            _ => unreachable!("opcode routed by step"),
        }
        Ok(None)
    }

    /// Marks, empty containers, and tuples, lists and dicts built from the stack.
    fn collection(&mut self, op: u8, at: usize) -> Result<(), PickleError> {
        let stack = &mut self.stack;
        match op {
            b'(' => stack.push(Item::Mark),
            b'}' => stack.push(Item::V(Value::Dict(Vec::new()))),
            b']' => stack.push(Item::V(Value::List(Vec::new()))),
            b')' => stack.push(Item::V(Value::Tuple(Vec::new()))),
            0x8f => stack.push(Item::V(Value::List(Vec::new()))), // EMPTY_SET, read as a list
            b't' => {
                let items = pop_mark(stack).map_err(fail(at))?;
                stack.push(Item::V(Value::Tuple(items)));
            }
            b'l' => {
                let items = pop_mark(stack).map_err(fail(at))?;
                stack.push(Item::V(Value::List(items)));
            }
            b'd' => {
                let items = pop_mark(stack).map_err(fail(at))?;
                stack.push(Item::V(Value::Dict(pairs(items).map_err(fail(at))?)));
            }
            0x85..=0x87 => {
                let n = (op - 0x84) as usize;
                if stack.len() < n {
                    return Err(fail(at)("tuple of missing values".into()));
                }
                let items: Result<Vec<Value>, String> = stack
                    .split_off(stack.len() - n)
                    .into_iter()
                    .map(value)
                    .collect();
                stack.push(Item::V(Value::Tuple(items.map_err(fail(at))?)));
            }
            _ => unreachable!("opcode routed by step"),
        }
        Ok(())
    }

    /// Ints, floats, None and booleans.
    fn scalar(&mut self, op: u8, at: usize) -> Result<(), PickleError> {
        let r = &mut self.r;
        let v = match op {
            b'J' => Value::Int(i32::from_le_bytes(r.array()?) as i64),
            b'K' => Value::Int(r.u8()? as i64),
            b'M' => Value::Int(u16::from_le_bytes(r.array()?) as i64),
            0x8a => {
                let n = r.u8()? as usize;
                let raw = r.take(n)?;
                if n > 8 {
                    return Err(fail(at)("integer too large".into()));
                }
                let mut buf = if raw.last().is_some_and(|b| b & 0x80 != 0) {
                    [0xff; 8]
                } else {
                    [0; 8]
                };
                buf[..n].copy_from_slice(raw);
                Value::Int(i64::from_le_bytes(buf))
            }
            b'G' => Value::Float(f64::from_be_bytes(r.array()?)),
            b'N' => Value::None,
            0x88 => Value::Bool(true),
            0x89 => Value::Bool(false),
            _ => unreachable!("opcode routed by step"),
        };
        self.stack.push(Item::V(v));
        Ok(())
    }

    /// Strings and bytes, each opcode with its own length encoding.
    fn text(&mut self, op: u8) -> Result<(), PickleError> {
        let n = match op {
            0x8c | b'U' | b'C' => self.r.u8()? as usize,
            b'X' | b'T' | b'B' => u32::from_le_bytes(self.r.array()?) as usize,
            0x8d | 0x8e | 0x96 => self.r.len8()?,
            _ => unreachable!("opcode routed by step"),
        };
        let v = match op {
            0x8c | b'X' | 0x8d => Value::Str(self.r.string(n)?),
            _ => Value::Bytes(self.r.take(n)?.to_vec()),
        };
        self.stack.push(Item::V(v));
        Ok(())
    }

    /// MEMOIZE, PUT and GET: stores the top of the stack, or pushes a stored value.
    fn memo_op(&mut self, op: u8, at: usize) -> Result<(), PickleError> {
        match op {
            0x94 => {
                let top = top(&self.stack).map_err(fail(at))?;
                self.memo.insert(self.memo.len(), top);
            }
            b'q' => {
                let i = self.r.u8()? as usize;
                self.memo.insert(i, top(&self.stack).map_err(fail(at))?);
            }
            b'r' => {
                let i = u32::from_le_bytes(self.r.array()?) as usize;
                self.memo.insert(i, top(&self.stack).map_err(fail(at))?);
            }
            b'h' | b'j' => {
                let i = if op == b'h' {
                    self.r.u8()? as usize
                } else {
                    u32::from_le_bytes(self.r.array()?) as usize
                };
                let v = self.memo.get(&i).cloned();
                self.stack.push(Item::V(
                    v.ok_or_else(|| fail(at)(format!("memo {i} unset")))?,
                ));
            }
            _ => unreachable!("opcode routed by step"),
        }
        Ok(())
    }

    /// Globals, calls (REDUCE, NEWOBJ) and BUILD, for the few objects understood.
    fn object(&mut self, op: u8, at: usize) -> Result<(), PickleError> {
        let stack = &mut self.stack;
        match op {
            b'c' => {
                let module = self.r.line()?;
                let name = self.r.line()?;
                stack.push(Item::V(Value::Global(module, name)));
            }
            0x93 => {
                let name = pop_value(stack).map_err(fail(at))?;
                let module = pop_value(stack).map_err(fail(at))?;
                match (module, name) {
                    (Value::Str(m), Value::Str(n)) => stack.push(Item::V(Value::Global(m, n))),
                    _ => return Err(fail(at)("STACK_GLOBAL needs two strings".into())),
                }
            }
            b'R' | 0x81 => {
                let args = pop_value(stack).map_err(fail(at))?;
                let callable = pop_value(stack).map_err(fail(at))?;
                stack.push(Item::V(call(callable, args).map_err(fail(at))?));
            }
            b'b' => {
                let state = pop_value(stack).map_err(fail(at))?;
                let obj = pop_value(stack).map_err(fail(at))?;
                stack.push(Item::V(build(obj, state).map_err(fail(at))?));
            }
            _ => unreachable!("opcode routed by step"),
        }
        Ok(())
    }

    /// SETITEM(S) and APPEND(S): fill the dict or list below the popped values.
    fn update(&mut self, op: u8, at: usize) -> Result<(), PickleError> {
        let stack = &mut self.stack;
        match op {
            b's' => {
                let v = pop_value(stack).map_err(fail(at))?;
                let k = pop_value(stack).map_err(fail(at))?;
                dict_insert(stack, vec![(k, v)]).map_err(fail(at))?;
            }
            b'u' => {
                let items = pop_mark(stack).map_err(fail(at))?;
                let p = pairs(items).map_err(fail(at))?;
                dict_insert(stack, p).map_err(fail(at))?;
            }
            b'a' => {
                let v = pop_value(stack).map_err(fail(at))?;
                list_extend(stack, vec![v]).map_err(fail(at))?;
            }
            b'e' | 0x90 => {
                let items = pop_mark(stack).map_err(fail(at))?;
                list_extend(stack, items).map_err(fail(at))?;
            }
            _ => unreachable!("opcode routed by step"),
        }
        Ok(())
    }
}

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], PickleError> {
        if self.b.len() - self.pos < n {
            return Err(PickleError {
                offset: self.pos,
                problem: format!("file ends early (needed {n} more bytes)"),
            });
        }
        let s = &self.b[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, PickleError> {
        Ok(self.take(1)?[0])
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], PickleError> {
        Ok(self.take(N)?.try_into().expect("length checked"))
    }
    fn len8(&mut self) -> Result<usize, PickleError> {
        let n = u64::from_le_bytes(self.array()?);
        usize::try_from(n).map_err(|_| PickleError {
            offset: self.pos,
            problem: "length too large".into(),
        })
    }
    fn string(&mut self, n: usize) -> Result<String, PickleError> {
        let at = self.pos;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| PickleError {
            offset: at,
            problem: "string is not UTF-8".into(),
        })
    }
    fn line(&mut self) -> Result<String, PickleError> {
        let start = self.pos;
        while self.u8()? != b'\n' {}
        String::from_utf8(self.b[start..self.pos - 1].to_vec()).map_err(|_| PickleError {
            offset: start,
            problem: "name is not UTF-8".into(),
        })
    }
}

fn value(i: Item) -> Result<Value, String> {
    match i {
        Item::V(v) => Ok(v),
        Item::Mark => Err("unexpected mark".into()),
    }
}

fn pop_value(stack: &mut Vec<Item>) -> Result<Value, String> {
    value(stack.pop().ok_or("stack is empty")?)
}

fn top(stack: &[Item]) -> Result<Value, String> {
    match stack.last() {
        Some(Item::V(v)) => Ok(v.clone()),
        _ => Err("nothing to memoise".into()),
    }
}

fn pop_mark(stack: &mut Vec<Item>) -> Result<Vec<Value>, String> {
    let m = stack
        .iter()
        .rposition(|i| matches!(i, Item::Mark))
        .ok_or("no mark on the stack")?;
    let items = stack.split_off(m + 1);
    stack.pop();
    items.into_iter().map(value).collect()
}

fn pairs(items: Vec<Value>) -> Result<Vec<(Value, Value)>, String> {
    if !items.len().is_multiple_of(2) {
        return Err("odd number of dict items".into());
    }
    let mut it = items.into_iter();
    let mut out = Vec::new();
    while let (Some(k), Some(v)) = (it.next(), it.next()) {
        out.push((k, v));
    }
    Ok(out)
}

fn dict_insert(stack: &mut [Item], new: Vec<(Value, Value)>) -> Result<(), String> {
    match stack.last_mut() {
        Some(Item::V(Value::Dict(items))) => {
            for (k, v) in new {
                match items.iter_mut().find(|(x, _)| *x == k) {
                    Some(slot) => slot.1 = v,
                    None => items.push((k, v)),
                }
            }
            Ok(())
        }
        _ => Err("SETITEM(S) on something that is not a dict".into()),
    }
}

fn list_extend(stack: &mut [Item], new: Vec<Value>) -> Result<(), String> {
    match stack.last_mut() {
        Some(Item::V(Value::List(items))) => {
            items.extend(new);
            Ok(())
        }
        _ => Err("APPEND(S) on something that is not a list".into()),
    }
}

fn is_numpy(module: &str) -> bool {
    matches!(
        module,
        "numpy.core.multiarray"
            | "numpy._core.multiarray"
            | "numpy.core.numeric"
            | "numpy._core.numeric"
            | "numpy"
    )
}

/// The few callables FrankMocap's pickles use.
fn call(callable: Value, args: Value) -> Result<Value, String> {
    let Value::Global(module, name) = &callable else {
        return Ok(Value::Opaque("call of a non-global".into()));
    };
    let args = match args {
        Value::Tuple(a) => a,
        other => vec![other],
    };
    Ok(match (module.as_str(), name.as_str()) {
        ("collections", "OrderedDict") | ("builtins", "dict") => Value::Dict(Vec::new()),
        (m, "_reconstruct") if is_numpy(m) => Value::Opaque(ARRAY_PENDING.into()),
        (m, "dtype") if is_numpy(m) => match args.first() {
            Some(Value::Str(code)) => Value::Dtype(code.clone(), false),
            _ => return Err("numpy.dtype without a type code".into()),
        },
        (m, "_frombuffer") if is_numpy(m) => {
            // (buffer, dtype, shape, order)
            match (args.first(), args.get(1), args.get(2)) {
                (
                    Some(Value::Bytes(b)),
                    Some(Value::Dtype(code, big)),
                    Some(Value::Tuple(shape)),
                ) => array(b, code, *big, shape)?,
                _ => return Err("numpy _frombuffer with unexpected arguments".into()),
            }
        }
        ("_codecs", "encode") => match args.first() {
            // Protocol 2 writes bytes as latin-1 text.
            Some(Value::Str(s)) => Value::Bytes(s.chars().map(|c| c as u32 as u8).collect()),
            _ => return Err("_codecs.encode without a string".into()),
        },
        _ => Value::Opaque(format!("{module}.{name}")),
    })
}

/// `BUILD`: numpy arrays and dtypes get their state; other objects stay opaque.
fn build(obj: Value, state: Value) -> Result<Value, String> {
    match obj {
        Value::Opaque(ref s) if s == ARRAY_PENDING => {
            // (version, shape, dtype, is_fortran, raw data)
            let Value::Tuple(st) = state else {
                return Err("numpy array state is not a tuple".into());
            };
            match (st.get(1), st.get(2), st.get(3), st.get(4)) {
                (
                    Some(Value::Tuple(shape)),
                    Some(Value::Dtype(code, big)),
                    Some(Value::Bool(fortran)),
                    Some(Value::Bytes(raw)),
                ) => {
                    if *fortran && shape.len() > 1 {
                        return Err("Fortran-ordered arrays are not supported".into());
                    }
                    array(raw, code, *big, shape)
                }
                (_, _, _, Some(Value::List(_))) => {
                    Err("numpy object arrays are not supported".into())
                }
                _ => Err("numpy array state has an unexpected layout".into()),
            }
        }
        Value::Dtype(code, _) => {
            // (version, byte order, ...)
            let big = matches!(&state, Value::Tuple(t) if matches!(t.get(1), Some(Value::Str(o)) if o == ">"));
            Ok(Value::Dtype(code, big))
        }
        Value::Dict(mut items) => {
            if let Value::Dict(more) = state {
                items.extend(more);
            }
            Ok(Value::Dict(items))
        }
        other => Ok(other),
    }
}

fn array(raw: &[u8], code: &str, big: bool, shape: &[Value]) -> Result<Value, String> {
    let shape: Vec<usize> = shape
        .iter()
        .map(|v| match v {
            Value::Int(n) if *n >= 0 => Ok(*n as usize),
            _ => Err("array shape is not a tuple of sizes".to_string()),
        })
        .collect::<Result<_, _>>()?;
    let count: usize = shape.iter().product();
    let width = match code {
        "f4" | "i4" | "u4" => 4,
        "f8" | "i8" | "u8" => 8,
        "f2" | "i2" | "u2" => 2,
        "i1" | "u1" | "b1" => 1,
        other => return Err(format!("numpy dtype `{other}` is not supported")),
    };
    if raw.len() != count * width {
        return Err(format!(
            "array of shape {shape:?} and dtype {code} needs {} bytes, has {}",
            count * width,
            raw.len()
        ));
    }
    let data = raw
        .chunks_exact(width)
        .map(|c| {
            let mut b = c.to_vec();
            if big {
                b.reverse();
            }
            match code {
                "f4" => f32::from_le_bytes(b.try_into().expect("4")) as f64,
                "f8" => f64::from_le_bytes(b.try_into().expect("8")),
                "f2" => half(u16::from_le_bytes(b.try_into().expect("2"))),
                "i4" => i32::from_le_bytes(b.try_into().expect("4")) as f64,
                "u4" => u32::from_le_bytes(b.try_into().expect("4")) as f64,
                "i8" => i64::from_le_bytes(b.try_into().expect("8")) as f64,
                "u8" => u64::from_le_bytes(b.try_into().expect("8")) as f64,
                "i2" => i16::from_le_bytes(b.try_into().expect("2")) as f64,
                "u2" => u16::from_le_bytes(b.try_into().expect("2")) as f64,
                "i1" => b[0] as i8 as f64,
                _ => b[0] as f64,
            }
        })
        .collect();
    Ok(Value::Array { shape, data })
}

fn half(h: u16) -> f64 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = ((h >> 10) & 0x1f) as i32;
    let frac = (h & 0x3ff) as f64;
    sign * match exp {
        0 => frac * 2f64.powi(-24),
        31 => {
            if frac == 0.0 {
                f64::INFINITY
            } else {
                f64::NAN
            }
        }
        e => (1.0 + frac / 1024.0) * 2f64.powi(e - 15),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `pickle.dumps(OrderedDict(a=1, b=[2.5, 'x'], c=None), protocol=4)`, hand-assembled.
    #[test]
    fn reads_an_ordered_dict() {
        let mut p = vec![0x80, 4];
        p.push(0x8c);
        p.push(11);
        p.extend(b"collections");
        p.push(0x8c);
        p.push(11);
        p.extend(b"OrderedDict");
        p.push(0x93);
        p.push(b')');
        p.push(b'R');
        p.push(b'(');
        p.extend([0x8c, 1, b'a', b'K', 1]);
        p.extend([0x8c, 1, b'b', b']', b'(', b'G']);
        p.extend(2.5f64.to_be_bytes());
        p.extend([0x8c, 1, b'x', b'e']);
        p.extend([0x8c, 1, b'c', b'N', b'u', b'.']);
        let v = parse(&p).unwrap();
        assert_eq!(v.get("a"), Some(&Value::Int(1)));
        assert_eq!(
            v.get("b"),
            Some(&Value::List(vec![
                Value::Float(2.5),
                Value::Str("x".into())
            ]))
        );
        assert_eq!(v.get("c"), Some(&Value::None));
    }

    #[test]
    fn damaged_input_is_an_error_with_an_offset() {
        assert_eq!(
            parse(&[0x80, 4, b'K']).unwrap_err().problem,
            "file ends early (needed 1 more bytes)"
        );
        let e = parse(&[0x80, 9]).unwrap_err();
        assert!(e.problem.contains("protocol 9"));
        let e = parse(&[0x80, 4, 0xff]).unwrap_err();
        assert_eq!(e.offset, 2);
        assert!(parse(&[0x80, 4, b'.']).is_err());
        assert!(parse(b"").is_err());
    }

    #[test]
    fn half_floats() {
        assert_eq!(half(0x3c00), 1.0);
        assert_eq!(half(0xc000), -2.0);
        assert_eq!(half(0x0000), 0.0);
    }
}
