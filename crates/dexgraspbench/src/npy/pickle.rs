//! The minimal pickle subset that NumPy's `np.save(path, dict)` produces (an object array
//! holding a dict of strings, Python floats/ints/bools, NumPy scalars and NumPy numeric arrays),
//! for reading, and a writer for the same subset.
//!
//! Reading runs a small stack machine over these opcodes (protocols 0–5 framing):
//! `PROTO FRAME STOP MARK POP EMPTY_DICT EMPTY_LIST EMPTY_TUPLE TUPLE TUPLE1 TUPLE2 TUPLE3
//! SETITEM SETITEMS APPEND APPENDS BININT BININT1 BININT2 LONG1 BINFLOAT NONE NEWTRUE NEWFALSE
//! SHORT_BINUNICODE BINUNICODE BINUNICODE8 SHORT_BINBYTES BINBYTES BINBYTES8 SHORT_BINSTRING
//! BINSTRING GLOBAL STACK_GLOBAL MEMOIZE BINPUT LONG_BINPUT BINGET LONG_BINGET REDUCE BUILD`.
//! The only callables it accepts are `numpy[._]core.multiarray._reconstruct`,
//! `numpy[._]core.multiarray.scalar`, `numpy.dtype` and `_codecs.encode`; anything else is an
//! error (so nothing arbitrary is ever "executed").

use std::collections::HashMap;

/// A decoded value.
#[derive(Clone, Debug, PartialEq)]
pub enum PyValue {
    /// `None`.
    None,
    /// `bool` or `numpy.bool_`.
    Bool(bool),
    /// `int` or a NumPy integer scalar.
    Int(i64),
    /// `float` or a NumPy float scalar.
    Float(f64),
    /// `str`.
    Str(String),
    /// `bytes`.
    Bytes(Vec<u8>),
    /// `list` or `tuple`.
    List(Vec<PyValue>),
    /// `dict` with string keys (insertion order).
    Dict(Vec<(String, PyValue)>),
    /// A NumPy numeric array, converted to f64, C order.
    Array {
        shape: Vec<usize>,
        dtype: String,
        data: Vec<f64>,
    },
}

/// Values on the machine's stack: immutable scalars inline, mutable objects by arena index.
#[derive(Clone, Debug)]
enum V {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(String),
    Bytes(Vec<u8>),
    Tuple(Vec<V>),
    Global(String, String),
    Obj(usize),
    Mark,
}

#[derive(Debug)]
enum Obj {
    List(Vec<V>),
    Dict(Vec<(V, V)>),
    /// `numpy.dtype(descr)`, byte order set by BUILD.
    Dtype {
        descr: String,
        byteorder: String,
    },
    /// `_reconstruct(ndarray, ...)`, filled by BUILD.
    Array {
        shape: Vec<usize>,
        dtype: Option<usize>,
        payload: Option<V>,
    },
}

struct Machine<'a> {
    b: &'a [u8],
    i: usize,
    stack: Vec<V>,
    memo: HashMap<u32, V>,
    arena: Vec<Obj>,
}

type R<T> = Result<T, String>;

impl<'a> Machine<'a> {
    fn take(&mut self, n: usize) -> R<&'a [u8]> {
        if self.i + n > self.b.len() {
            return Err(format!("truncated at byte {} (needed {n} more)", self.i));
        }
        let s = &self.b[self.i..self.i + n];
        self.i += n;
        Ok(s)
    }
    fn u8(&mut self) -> R<u8> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> R<u32> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn u64(&mut self) -> R<u64> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn pop(&mut self) -> R<V> {
        self.stack
            .pop()
            .ok_or_else(|| format!("stack underflow at byte {}", self.i))
    }
    fn pop_mark(&mut self) -> R<Vec<V>> {
        let pos = self
            .stack
            .iter()
            .rposition(|v| matches!(v, V::Mark))
            .ok_or_else(|| format!("no MARK before byte {}", self.i))?;
        let items = self.stack.split_off(pos + 1);
        self.stack.pop();
        Ok(items)
    }
    fn line(&mut self) -> R<String> {
        let start = self.i;
        while self.i < self.b.len() && self.b[self.i] != b'\n' {
            self.i += 1;
        }
        if self.i >= self.b.len() {
            return Err("unterminated GLOBAL line".into());
        }
        let s = String::from_utf8(self.b[start..self.i].to_vec())
            .map_err(|_| "GLOBAL name is not UTF-8".to_string())?;
        self.i += 1;
        Ok(s)
    }
    fn utf8(&mut self, n: usize) -> R<V> {
        let s = self.take(n)?;
        Ok(V::Str(
            String::from_utf8(s.to_vec()).map_err(|_| "a string is not UTF-8".to_string())?,
        ))
    }
    fn new_obj(&mut self, o: Obj) -> V {
        self.arena.push(o);
        V::Obj(self.arena.len() - 1)
    }
    fn top_obj(&mut self, what: &str) -> R<usize> {
        match self.stack.last() {
            Some(V::Obj(k)) => Ok(*k),
            other => Err(format!("{what} on a non-container ({other:?})")),
        }
    }

    fn run(mut self) -> R<PyValue> {
        loop {
            let op = self.u8()?;
            match op {
                0x80 => {
                    self.u8()?;
                }
                0x95 => {
                    self.u64()?;
                }
                b'.' => {
                    let v = self.pop()?;
                    return self.finish(&v, 0);
                }
                b'(' => self.stack.push(V::Mark),
                b'0' => {
                    self.pop()?;
                }
                b'}' => {
                    let v = self.new_obj(Obj::Dict(Vec::new()));
                    self.stack.push(v)
                }
                b']' => {
                    let v = self.new_obj(Obj::List(Vec::new()));
                    self.stack.push(v)
                }
                b')' => self.stack.push(V::Tuple(Vec::new())),
                b't' => {
                    let items = self.pop_mark()?;
                    self.stack.push(V::Tuple(items))
                }
                0x85..=0x87 => {
                    let n = (op - 0x84) as usize;
                    if self.stack.len() < n {
                        return Err("stack underflow in TUPLEn".into());
                    }
                    let items = self.stack.split_off(self.stack.len() - n);
                    self.stack.push(V::Tuple(items))
                }
                b's' | b'u' => {
                    let items = if op == b's' {
                        let v = self.pop()?;
                        let k = self.pop()?;
                        vec![k, v]
                    } else {
                        self.pop_mark()?
                    };
                    if items.len() % 2 != 0 {
                        return Err("SETITEMS with an odd item count".into());
                    }
                    let k = self.top_obj("SETITEM")?;
                    let Obj::Dict(d) = &mut self.arena[k] else {
                        return Err("SETITEM on a non-dict".into());
                    };
                    let mut it = items.into_iter();
                    while let (Some(a), Some(b)) = (it.next(), it.next()) {
                        d.push((a, b));
                    }
                }
                b'a' | b'e' => {
                    let items = if op == b'a' {
                        vec![self.pop()?]
                    } else {
                        self.pop_mark()?
                    };
                    let k = self.top_obj("APPEND")?;
                    let Obj::List(l) = &mut self.arena[k] else {
                        return Err("APPEND on a non-list".into());
                    };
                    l.extend(items);
                }
                b'J' => {
                    let v = i32::from_le_bytes(self.take(4)?.try_into().expect("4 bytes"));
                    self.stack.push(V::Int(v as i64))
                }
                b'K' => {
                    let v = self.u8()?;
                    self.stack.push(V::Int(v as i64))
                }
                b'M' => {
                    let v = u16::from_le_bytes(self.take(2)?.try_into().expect("2 bytes"));
                    self.stack.push(V::Int(v as i64))
                }
                0x8a => {
                    let n = self.u8()? as usize;
                    let bytes = self.take(n)?;
                    if n > 8 {
                        return Err(format!("LONG1 of {n} bytes does not fit in 64 bits"));
                    }
                    let mut buf = [if bytes.last().is_some_and(|b| b & 0x80 != 0) {
                        0xff
                    } else {
                        0
                    }; 8];
                    buf[..n].copy_from_slice(bytes);
                    self.stack.push(V::Int(i64::from_le_bytes(buf)))
                }
                b'G' => {
                    let v = f64::from_be_bytes(self.take(8)?.try_into().expect("8 bytes"));
                    self.stack.push(V::Float(v))
                }
                b'N' => self.stack.push(V::None),
                0x88 => self.stack.push(V::Bool(true)),
                0x89 => self.stack.push(V::Bool(false)),
                0x8c => {
                    let n = self.u8()? as usize;
                    let v = self.utf8(n)?;
                    self.stack.push(v)
                }
                b'X' => {
                    let n = self.u32()? as usize;
                    let v = self.utf8(n)?;
                    self.stack.push(v)
                }
                0x8d => {
                    let n = self.u64()? as usize;
                    let v = self.utf8(n)?;
                    self.stack.push(v)
                }
                b'C' | b'U' => {
                    let n = self.u8()? as usize;
                    let v = self.take(n)?.to_vec();
                    self.stack.push(V::Bytes(v))
                }
                b'B' | b'T' => {
                    let n = self.u32()? as usize;
                    let v = self.take(n)?.to_vec();
                    self.stack.push(V::Bytes(v))
                }
                0x8e => {
                    let n = self.u64()? as usize;
                    let v = self.take(n)?.to_vec();
                    self.stack.push(V::Bytes(v))
                }
                b'c' => {
                    let m = self.line()?;
                    let n = self.line()?;
                    self.stack.push(V::Global(m, n))
                }
                0x93 => {
                    let n = self.pop()?;
                    let m = self.pop()?;
                    match (m, n) {
                        (V::Str(m), V::Str(n)) => self.stack.push(V::Global(m, n)),
                        _ => return Err("STACK_GLOBAL without two strings".into()),
                    }
                }
                0x94 => {
                    let v = self
                        .stack
                        .last()
                        .cloned()
                        .ok_or("MEMOIZE on an empty stack")?;
                    let k = self.memo.len() as u32;
                    self.memo.insert(k, v);
                }
                b'q' | b'r' => {
                    let k = if op == b'q' {
                        self.u8()? as u32
                    } else {
                        self.u32()?
                    };
                    let v = self.stack.last().cloned().ok_or("PUT on an empty stack")?;
                    self.memo.insert(k, v);
                }
                b'h' | b'j' => {
                    let k = if op == b'h' {
                        self.u8()? as u32
                    } else {
                        self.u32()?
                    };
                    let v = self
                        .memo
                        .get(&k)
                        .cloned()
                        .ok_or_else(|| format!("GET of unknown memo key {k}"))?;
                    self.stack.push(v)
                }
                b'R' => {
                    let args = self.pop()?;
                    let f = self.pop()?;
                    let v = self.reduce(f, args)?;
                    self.stack.push(v)
                }
                b'b' => {
                    let state = self.pop()?;
                    let k = self.top_obj("BUILD")?;
                    self.build(k, state)?;
                }
                other => {
                    return Err(format!(
                        "opcode 0x{other:02x} at byte {} is not supported",
                        self.i - 1
                    ));
                }
            }
        }
    }

    fn reduce(&mut self, f: V, args: V) -> R<V> {
        let V::Global(m, n) = f else {
            return Err("REDUCE of a non-global callable".into());
        };
        let V::Tuple(args) = args else {
            return Err(format!("REDUCE of {m}.{n} without an argument tuple"));
        };
        let numpy_ma = m == "numpy.core.multiarray" || m == "numpy._core.multiarray";
        match (m.as_str(), n.as_str()) {
            (_, "_reconstruct") if numpy_ma => {
                match args.first() {
                    Some(V::Global(am, an)) if am == "numpy" && an == "ndarray" => {}
                    _ => return Err("_reconstruct of something other than numpy.ndarray".into()),
                }
                Ok(self.new_obj(Obj::Array {
                    shape: Vec::new(),
                    dtype: None,
                    payload: None,
                }))
            }
            ("numpy", "dtype") => match args.first() {
                Some(V::Str(d)) => Ok(self.new_obj(Obj::Dtype {
                    descr: d.clone(),
                    byteorder: "=".into(),
                })),
                _ => Err("numpy.dtype without a type string".into()),
            },
            (_, "scalar") if numpy_ma => {
                let (Some(V::Obj(dk)), Some(V::Bytes(raw))) = (args.first(), args.get(1)) else {
                    return Err("numpy scalar without (dtype, bytes)".into());
                };
                let (descr, bo) = self.dtype_of(*dk)?;
                let vals = decode(&descr, &bo, raw)?;
                if vals.len() != 1 {
                    return Err(format!("numpy scalar of {} values", vals.len()));
                }
                Ok(match descr.as_bytes()[0] {
                    b'f' => V::Float(vals[0]),
                    b'b' => V::Bool(vals[0] != 0.0),
                    _ => V::Int(vals[0] as i64),
                })
            }
            ("_codecs", "encode") => match args.first() {
                // Protocol 2 writes bytes as _codecs.encode(str, 'latin1').
                Some(V::Str(s)) => Ok(V::Bytes(s.chars().map(|c| c as u32 as u8).collect())),
                _ => Err("_codecs.encode without a string".into()),
            },
            _ => Err(format!("the callable {m}.{n} is not supported")),
        }
    }

    fn dtype_of(&self, k: usize) -> R<(String, String)> {
        match &self.arena[k] {
            Obj::Dtype { descr, byteorder } => Ok((descr.clone(), byteorder.clone())),
            _ => Err("expected a numpy dtype".into()),
        }
    }

    fn build(&mut self, k: usize, state: V) -> R<()> {
        let V::Tuple(st) = state else {
            return Err("BUILD state is not a tuple".into());
        };
        match &mut self.arena[k] {
            Obj::Dtype { byteorder, .. } => {
                if let Some(V::Str(b)) = st.get(1) {
                    *byteorder = b.clone();
                }
                Ok(())
            }
            Obj::Array { .. } => {
                // (version, shape, dtype, is_fortran, data)
                if st.len() != 5 {
                    return Err(format!("ndarray state of {} items, expected 5", st.len()));
                }
                let V::Tuple(shape) = &st[1] else {
                    return Err("ndarray shape is not a tuple".into());
                };
                let shape: Vec<usize> = shape
                    .iter()
                    .map(|s| match s {
                        V::Int(v) if *v >= 0 => Ok(*v as usize),
                        _ => Err("ndarray shape entry is not a non-negative int".to_string()),
                    })
                    .collect::<R<_>>()?;
                let V::Obj(dk) = st[2] else {
                    return Err("ndarray dtype is not a dtype".into());
                };
                if matches!(st[3], V::Bool(true)) && shape.len() > 1 {
                    return Err("Fortran-ordered arrays are not supported".into());
                }
                let payload = st[4].clone();
                if let Obj::Array {
                    shape: s,
                    dtype,
                    payload: p,
                } = &mut self.arena[k]
                {
                    *s = shape;
                    *dtype = Some(dk);
                    *p = Some(payload);
                }
                Ok(())
            }
            _ => Err("BUILD on an object that is neither a dtype nor an ndarray".into()),
        }
    }

    fn finish(&self, v: &V, depth: usize) -> R<PyValue> {
        if depth > 64 {
            return Err("nesting deeper than 64".into());
        }
        Ok(match v {
            V::None => PyValue::None,
            V::Bool(b) => PyValue::Bool(*b),
            V::Int(i) => PyValue::Int(*i),
            V::Float(f) => PyValue::Float(*f),
            V::Str(s) => PyValue::Str(s.clone()),
            V::Bytes(b) => PyValue::Bytes(b.clone()),
            V::Tuple(t) => PyValue::List(
                t.iter()
                    .map(|x| self.finish(x, depth + 1))
                    .collect::<R<_>>()?,
            ),
            V::Global(m, n) => return Err(format!("a bare global {m}.{n} in the data")),
            V::Mark => return Err("a MARK left in the data".into()),
            V::Obj(k) => match &self.arena[*k] {
                Obj::List(l) => PyValue::List(
                    l.iter()
                        .map(|x| self.finish(x, depth + 1))
                        .collect::<R<_>>()?,
                ),
                Obj::Dict(d) => PyValue::Dict(
                    d.iter()
                        .map(|(a, b)| match a {
                            V::Str(s) => Ok((s.clone(), self.finish(b, depth + 1)?)),
                            other => Err(format!("dict key {other:?} is not a string")),
                        })
                        .collect::<R<_>>()?,
                ),
                Obj::Dtype { descr, .. } => PyValue::Str(format!("dtype({descr})")),
                Obj::Array {
                    shape,
                    dtype,
                    payload,
                } => {
                    let dk = dtype.ok_or("an ndarray that was never built")?;
                    let (descr, bo) = self.dtype_of(dk)?;
                    let count: usize = shape.iter().product();
                    match (descr.as_bytes().first(), payload) {
                        (Some(b'O'), Some(V::Obj(lk))) => {
                            let Obj::List(items) = &self.arena[*lk] else {
                                return Err("object array data is not a list".into());
                            };
                            if items.len() != count {
                                return Err(format!(
                                    "object array of shape {shape:?} holds {} items",
                                    items.len()
                                ));
                            }
                            let vals: Vec<PyValue> = items
                                .iter()
                                .map(|x| self.finish(x, depth + 1))
                                .collect::<R<_>>()?;
                            if shape.is_empty() {
                                vals.into_iter().next().expect("one item")
                            } else {
                                PyValue::List(vals)
                            }
                        }
                        (_, Some(V::Bytes(raw))) => {
                            let data = decode(&descr, &bo, raw)?;
                            if data.len() != count {
                                return Err(format!(
                                    "array of shape {shape:?} has {} values",
                                    data.len()
                                ));
                            }
                            PyValue::Array {
                                shape: shape.clone(),
                                dtype: descr,
                                data,
                            }
                        }
                        _ => {
                            return Err(format!(
                                "array of dtype {descr} with an unsupported payload"
                            ));
                        }
                    }
                }
            },
        })
    }
}

/// Decodes raw little/big-endian numbers of a NumPy type string (`f4`, `<f8`, `i8`, `u1`, `b1`).
pub(crate) fn decode(descr: &str, byteorder: &str, raw: &[u8]) -> R<Vec<f64>> {
    let (order, code) = match descr.as_bytes().first() {
        Some(b'<' | b'>' | b'|' | b'=') => (&descr[..1], &descr[1..]),
        _ => (byteorder, descr),
    };
    let big = order == ">";
    let (kind, size) = code.split_at(1);
    let size: usize = size
        .parse()
        .map_err(|_| format!("dtype {descr:?} is not supported"))?;
    if size == 0 || raw.len() % size != 0 {
        return Err(format!(
            "{} bytes do not divide into {descr} values",
            raw.len()
        ));
    }
    let mut out = Vec::with_capacity(raw.len() / size);
    for c in raw.chunks_exact(size) {
        let mut b = c.to_vec();
        if big {
            b.reverse();
        }
        let v = match (kind, size) {
            ("f", 4) => f32::from_le_bytes(b[..4].try_into().expect("4")) as f64,
            ("f", 8) => f64::from_le_bytes(b[..8].try_into().expect("8")),
            ("i", 1) => b[0] as i8 as f64,
            ("i", 2) => i16::from_le_bytes(b[..2].try_into().expect("2")) as f64,
            ("i", 4) => i32::from_le_bytes(b[..4].try_into().expect("4")) as f64,
            ("i", 8) => i64::from_le_bytes(b[..8].try_into().expect("8")) as f64,
            ("u", 1) | ("b", 1) => b[0] as f64,
            ("u", 2) => u16::from_le_bytes(b[..2].try_into().expect("2")) as f64,
            ("u", 4) => u32::from_le_bytes(b[..4].try_into().expect("4")) as f64,
            ("u", 8) => u64::from_le_bytes(b[..8].try_into().expect("8")) as f64,
            _ => {
                return Err(format!(
                    "dtype {descr:?} is not supported (floats, ints, bools only)"
                ));
            }
        };
        out.push(v);
    }
    Ok(out)
}

/// Unpickles `bytes` into a [`PyValue`]. The error names the opcode or callable.
pub fn unpickle(bytes: &[u8]) -> Result<PyValue, String> {
    Machine {
        b: bytes,
        i: 0,
        stack: Vec::new(),
        memo: HashMap::new(),
        arena: Vec::new(),
    }
    .run()
}

/// Pickles (protocol 3, as `np.save` does) a 0-d object array holding `value`, the way `np.save` stores a dict.
/// Supports every [`PyValue`]; arrays are written as little-endian `f8`.
pub fn pickle_object_scalar(value: &PyValue) -> Vec<u8> {
    let mut w = Writer { out: vec![0x80, 3] };
    w.array_prelude();
    // state: (1, (), dtype('O8') built '|', False, [value])
    w.out.push(b'(');
    w.int(1);
    w.out.push(b')');
    w.dtype("O8", "|");
    w.out.push(0x89);
    w.out.push(b']');
    w.value(value);
    w.out.push(b'a');
    w.out.push(b't');
    w.out.push(b'b');
    w.out.push(b'.');
    w.out
}

struct Writer {
    out: Vec<u8>,
}

impl Writer {
    fn global(&mut self, m: &str, n: &str) {
        self.out.push(b'c');
        self.out.extend_from_slice(format!("{m}\n{n}\n").as_bytes());
    }
    fn int(&mut self, v: i64) {
        if (0..256).contains(&v) {
            self.out.push(b'K');
            self.out.push(v as u8);
        } else if (i32::MIN as i64..=i32::MAX as i64).contains(&v) {
            self.out.push(b'J');
            self.out.extend_from_slice(&(v as i32).to_le_bytes());
        } else {
            self.out.push(0x8a);
            self.out.push(8);
            self.out.extend_from_slice(&v.to_le_bytes());
        }
    }
    fn str(&mut self, s: &str) {
        self.out.push(b'X');
        self.out.extend_from_slice(&(s.len() as u32).to_le_bytes());
        self.out.extend_from_slice(s.as_bytes());
    }
    fn bytes(&mut self, b: &[u8]) {
        self.out.push(b'B');
        self.out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        self.out.extend_from_slice(b);
    }
    /// `_reconstruct(ndarray, (0,), b'b')`
    fn array_prelude(&mut self) {
        self.global("numpy.core.multiarray", "_reconstruct");
        self.global("numpy", "ndarray");
        self.int(0);
        self.out.push(0x85);
        self.bytes(b"b");
        self.out.push(0x87);
        self.out.push(b'R');
    }
    /// `dtype(descr, False, True)` built with byte order `bo`.
    fn dtype(&mut self, descr: &str, bo: &str) {
        self.global("numpy", "dtype");
        self.str(descr);
        self.out.push(0x89);
        self.out.push(0x88);
        self.out.push(0x87);
        self.out.push(b'R');
        self.out.push(b'(');
        self.int(3);
        self.str(bo);
        self.out.extend_from_slice(b"NNN");
        self.int(-1);
        self.int(-1);
        self.int(if descr.starts_with('O') { 63 } else { 0 });
        self.out.push(b't');
        self.out.push(b'b');
    }
    fn value(&mut self, v: &PyValue) {
        match v {
            PyValue::None => self.out.push(b'N'),
            PyValue::Bool(b) => self.out.push(if *b { 0x88 } else { 0x89 }),
            PyValue::Int(i) => self.int(*i),
            PyValue::Float(f) => {
                self.out.push(b'G');
                self.out.extend_from_slice(&f.to_be_bytes());
            }
            PyValue::Str(s) => self.str(s),
            PyValue::Bytes(b) => self.bytes(b),
            PyValue::List(l) => {
                self.out.push(b']');
                if !l.is_empty() {
                    self.out.push(b'(');
                    for x in l {
                        self.value(x);
                    }
                    self.out.push(b'e');
                }
            }
            PyValue::Dict(d) => {
                self.out.push(b'}');
                if !d.is_empty() {
                    self.out.push(b'(');
                    for (k, x) in d {
                        self.str(k);
                        self.value(x);
                    }
                    self.out.push(b'u');
                }
            }
            PyValue::Array { shape, data, .. } => {
                self.array_prelude();
                self.out.push(b'(');
                self.int(1);
                self.out.push(b'(');
                for s in shape {
                    self.int(*s as i64);
                }
                self.out.push(b't');
                self.dtype("f8", "<");
                self.out.push(0x89);
                let raw: Vec<u8> = data.iter().flat_map(|x| x.to_le_bytes()).collect();
                self.bytes(&raw);
                self.out.push(b't');
                self.out.push(b'b');
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writer_output_reads_back_identically() {
        let v = PyValue::Dict(vec![
            ("obj_path".into(), PyValue::Str("assets/objé".into())),
            ("obj_scale".into(), PyValue::Float(0.06)),
            ("n".into(), PyValue::Int(-70000)),
            ("flag".into(), PyValue::Bool(true)),
            ("none".into(), PyValue::None),
            (
                "q".into(),
                PyValue::Array {
                    shape: vec![2, 3],
                    dtype: "f8".into(),
                    data: vec![1.0, -2.5, 3.0, 0.0, 1e-9, 7.0],
                },
            ),
            (
                "l".into(),
                PyValue::List(vec![PyValue::Int(1), PyValue::Str("x".into())]),
            ),
        ]);
        let bytes = pickle_object_scalar(&v);
        let back = unpickle(&bytes).unwrap();
        assert_eq!(back, v);
    }

    #[test]
    fn unsupported_callables_and_opcodes_are_named() {
        // GLOBAL os.system, then REDUCE: must be refused, never run.
        let mut b = vec![0x80, 2];
        b.extend_from_slice(b"cos\nsystem\nX\x02\x00\x00\x00ls\x85R.");
        let e = unpickle(&b).unwrap_err();
        assert!(e.contains("os.system"), "{e}");
        let e = unpickle(&[0x80, 2, 0xff]).unwrap_err();
        assert!(e.contains("0xff"), "{e}");
        let e = unpickle(&[0x80, 2, b'X', 9, 0, 0, 0, b'a']).unwrap_err();
        assert!(e.contains("truncated"), "{e}");
    }

    #[test]
    fn protocol_2_bytes_via_codecs_encode_are_read() {
        // _codecs.encode('\xff\x00\x00', 'latin1')
        let mut b = vec![0x80, 2];
        b.extend_from_slice(
            b"c_codecs\nencode\nX\x04\x00\x00\x00\xc3\xbf\x00\x00X\x06\x00\x00\x00latin1\x86R.",
        );
        // the str is "\u{ff}\0\0" (UTF-8 c3 bf 00 00)
        assert_eq!(unpickle(&b).unwrap(), PyValue::Bytes(vec![0xff, 0, 0]));
    }

    #[test]
    fn decode_handles_byte_orders_and_sizes() {
        assert_eq!(
            decode("<f4", "=", &1.5f32.to_le_bytes()).unwrap(),
            vec![1.5]
        );
        assert_eq!(
            decode("f8", ">", &(-2.0f64).to_be_bytes()).unwrap(),
            vec![-2.0]
        );
        assert_eq!(
            decode("i2", "<", &(-3i16).to_le_bytes()).unwrap(),
            vec![-3.0]
        );
        assert!(decode("c16", "<", &[0; 16]).unwrap_err().contains("c16"));
    }
}
