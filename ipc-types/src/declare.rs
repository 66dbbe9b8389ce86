//! The declaration machinery: each sample is written once, as a struct whose
//! fields carry their doc comment and, where needed, a `#[column(...)]`
//! attribute; `sample!` derives from it the Rust type, its [`Layout`]
//! (field names, types, offsets, units, docs), its [`Columns`](crate::Columns), and static
//! size, alignment and offset assertions. The C header, `docs/samples.md` and
//! the Python module are generated from the layouts (see [`crate::generate`]).

use crate::{Column, ColumnType, Value};

/// The type of one field (of one element, for an array field).
#[derive(Debug, Clone, Copy)]
pub enum FieldType {
    U32,
    U64,
    F64,
    /// A nested `#[repr(C)]` struct declared with `sample!` (the header).
    Struct(&'static Layout),
}

/// One field of a declared struct, as the compiler laid it out.
#[derive(Debug, Clone, Copy)]
pub struct Field {
    /// The Rust field name, also the C and Python name.
    pub name: &'static str,
    /// Element type.
    pub ty: FieldType,
    /// Number of elements: 1 for a scalar, 4 for a per-corner array (FL FR RL RR).
    pub len: usize,
    /// `core::mem::offset_of!` [bytes].
    pub offset: usize,
    /// `core::mem::size_of` of the whole field [bytes].
    pub size: usize,
    /// The field's doc comment (empty when it shares the one above it).
    pub doc: &'static str,
    /// The log columns this field becomes: none for padding, one for a
    /// scalar, four for a per-corner array, the nested struct's columns
    /// (each name after [`Field::prefix`]), or the flags word followed by one
    /// Bool column per bit.
    pub columns: &'static [Column],
    /// A nested struct's column-name prefix (`energy_`): "" for none and
    /// for every other field.
    pub prefix: &'static str,
}

/// The layout of one declared struct.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// The Rust type name (`PlantSample`).
    pub name: &'static str,
    /// The iceoryx2 type name of `#[type_name(...)]` (`savgs::PlantSample`).
    pub type_name: &'static str,
    pub doc: &'static str,
    pub size: usize,
    pub align: usize,
    pub fields: &'static [Field],
    /// Every log column, in the order of [`Columns::columns`](crate::Columns::columns).
    pub columns: &'static [Column],
}

/// A struct declared with `sample!`.
pub trait Described {
    const LAYOUT: Layout;
    /// Appends the values of [`Layout::columns`] to `out`.
    fn push_values(&self, out: &mut Vec<Value>);
}

/// A scalar field type.
pub trait Scalar: Copy {
    const FIELD_TYPE: FieldType;
    const COLUMN_TYPE: ColumnType;
    fn value(self) -> Value;
}

impl Scalar for u32 {
    const FIELD_TYPE: FieldType = FieldType::U32;
    const COLUMN_TYPE: ColumnType = ColumnType::U32;
    fn value(self) -> Value {
        Value::U32(self)
    }
}

impl Scalar for u64 {
    const FIELD_TYPE: FieldType = FieldType::U64;
    const COLUMN_TYPE: ColumnType = ColumnType::U64;
    fn value(self) -> Value {
        Value::U64(self)
    }
}

impl Scalar for f64 {
    const FIELD_TYPE: FieldType = FieldType::F64;
    const COLUMN_TYPE: ColumnType = ColumnType::F64;
    fn value(self) -> Value {
        Value::F64(self)
    }
}

/// The [`FieldType`] of a field's element type (a scalar or a declared struct).
pub trait FieldKind {
    const TYPE: FieldType;
}

impl<T: Scalar> FieldKind for T {
    const TYPE: FieldType = T::FIELD_TYPE;
}

/// Unit suffixes of field names and the unit each one means. A field's unit
/// is the longest of these its name ends with; a per-corner array's columns
/// put the corner before it (`link_speed_rad_s` -> `link_speed_fl_rad_s`).
pub const UNIT_SUFFIXES: &[(&str, &str)] = &[
    ("_rad_s2", "rad/s^2"),
    ("_rad_s", "rad/s"),
    ("_mps2", "m/s^2"),
    ("_mps", "m/s"),
    ("_rad", "rad"),
    ("_nm", "N m"),
    ("_ns", "ns"),
    ("_n", "N"),
    ("_m", "m"),
    ("_j", "J"),
    ("_w", "W"),
    ("_a", "A"),
    ("_v", "V"),
    ("_s", "s"),
];

/// Column-name infix of each corner, FL FR RL RR.
pub const CORNER_INFIXES: [&str; 4] = ["_fl", "_fr", "_rl", "_rr"];

const fn ends_with(s: &[u8], suffix: &[u8]) -> bool {
    if suffix.len() > s.len() {
        return false;
    }
    let start = s.len() - suffix.len();
    let mut i = 0;
    while i < suffix.len() {
        if s[start + i] != suffix[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Index into [`UNIT_SUFFIXES`] of the unit `name` ends with, if any.
pub const fn unit_suffix(name: &str) -> Option<usize> {
    let mut best: Option<usize> = None;
    let mut i = 0;
    while i < UNIT_SUFFIXES.len() {
        let s = UNIT_SUFFIXES[i].0.as_bytes();
        if ends_with(name.as_bytes(), s) {
            best = match best {
                Some(b) if UNIT_SUFFIXES[b].0.len() >= s.len() => Some(b),
                _ => Some(i),
            };
        }
        i += 1;
    }
    best
}

/// The unit of a field: from its name's suffix ([`UNIT_SUFFIXES`]), else the
/// bracket of its doc comment when it has exactly one (`[-]`), else "".
pub fn unit_of(name: &str, doc: &str) -> &'static str {
    if let Some(i) = unit_suffix(name) {
        return UNIT_SUFFIXES[i].1;
    }
    match doc_bracket(doc) {
        Some("-") => "-",
        _ => "",
    }
}

/// The text between `[` and `]` when the doc has exactly one such bracket
/// that is not an intra-doc link (`` [`Name`] ``).
pub fn doc_bracket(doc: &str) -> Option<&str> {
    let mut found = None;
    let mut rest = doc;
    while let Some(open) = rest.find('[') {
        let close = open + rest[open..].find(']')?;
        let inner = &rest[open + 1..close];
        if !inner.starts_with('`') {
            if found.is_some() {
                return None;
            }
            found = Some(inner);
        }
        rest = &rest[close + 1..];
    }
    found
}

/// The column name of corner `corner` of per-corner field `field`: the
/// corner's infix goes before the unit suffix. `N` must be `field.len() + 3`.
pub const fn corner_name<const N: usize>(field: &str, corner: usize) -> [u8; N] {
    let f = field.as_bytes();
    assert!(N == f.len() + 3, "corner_name: N must be the field name's length + 3");
    let at = match unit_suffix(field) {
        Some(i) => f.len() - UNIT_SUFFIXES[i].0.len(),
        None => f.len(),
    };
    let infix = CORNER_INFIXES[corner].as_bytes();
    let mut out = [0u8; N];
    let mut i = 0;
    while i < at {
        out[i] = f[i];
        i += 1;
    }
    out[at] = infix[0];
    out[at + 1] = infix[1];
    out[at + 2] = infix[2];
    while i < f.len() {
        out[i + 3] = f[i];
        i += 1;
    }
    out
}

/// `bytes` as a `&str` at compile time (the bytes come from field names).
pub const fn utf8(bytes: &'static [u8]) -> &'static str {
    match core::str::from_utf8(bytes) {
        Ok(s) => s,
        Err(_) => panic!("column name is not UTF-8"),
    }
}

/// Number of columns of `fields`.
pub const fn count_columns(fields: &[Field]) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < fields.len() {
        n += fields[i].columns.len();
        i += 1;
    }
    n
}

/// The columns of `fields`, concatenated at compile time.
pub const fn flatten_columns<const N: usize>(fields: &[Field]) -> [Column; N] {
    let mut out = [Column { name: "", ty: ColumnType::U32, deterministic: true }; N];
    let mut k = 0;
    let mut i = 0;
    while i < fields.len() {
        let mut j = 0;
        while j < fields[i].columns.len() {
            out[k] = fields[i].columns[j];
            k += 1;
            j += 1;
        }
        i += 1;
    }
    assert!(k == N, "flatten_columns: N is not the number of columns");
    out
}

/// Total length of the names of `columns`, each after `prefix` [bytes].
pub const fn prefixed_len(prefix: &str, columns: &[Column]) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < columns.len() {
        n += prefix.len() + columns[i].name.len();
        i += 1;
    }
    n
}

/// The names of `columns`, each after `prefix`, concatenated at compile
/// time. `B` must be [`prefixed_len`].
pub const fn prefixed_names<const B: usize>(prefix: &str, columns: &[Column]) -> [u8; B] {
    let mut out = [0u8; B];
    let mut k = 0;
    let mut i = 0;
    while i < columns.len() {
        let parts = [prefix.as_bytes(), columns[i].name.as_bytes()];
        let mut p = 0;
        while p < parts.len() {
            let mut j = 0;
            while j < parts[p].len() {
                out[k] = parts[p][j];
                k += 1;
                j += 1;
            }
            p += 1;
        }
        i += 1;
    }
    assert!(k == B, "prefixed_names: B is not the length of the prefixed names");
    out
}

/// `columns` renamed to the consecutive names in `names` (from
/// [`prefixed_names`] with the same `prefix`).
pub const fn prefixed_columns<const N: usize>(prefix: &str, names: &'static [u8], columns: &[Column]) -> [Column; N] {
    assert!(N == columns.len(), "prefixed_columns: N is not the number of columns");
    let mut out = [Column { name: "", ty: ColumnType::U32, deterministic: true }; N];
    let mut rest = names;
    let mut i = 0;
    while i < N {
        let (name, tail) = rest.split_at(prefix.len() + columns[i].name.len());
        out[i] = Column { name: utf8(name), ty: columns[i].ty, deterministic: columns[i].deterministic };
        rest = tail;
        i += 1;
    }
    assert!(rest.is_empty(), "prefixed_columns: names left over");
    out
}

/// Declares a `#[repr(C)]` sample struct and everything derived from it.
///
/// Field attributes (after the doc comment):
/// - none: one column per value named after the field, deterministic; a
///   `[T; 4]` field is per corner (FL FR RL RR), its columns named by
///   [`corner_name`];
/// - `#[column(nondeterministic)]`: the same, but left out of bit-for-bit
///   comparisons (wall-clock values, counts of real-time events);
/// - `#[column(bool)]`: a u32 logged as a Bool column (`!= 0`);
/// - `#[column(bits(name = MASK, ...))]`: a u32 flags word logged as itself
///   followed by one Bool column per bit;
/// - `#[column(flatten)]`: a nested declared struct, logged as its columns;
/// - `#[column(flatten(prefix = "energy_"))]`: the same, each column name
///   after the prefix (`engine_in_j` is logged as `energy_engine_in_j`);
/// - `#[column(padding)]`: explicit padding, not logged.
///
/// `#[layout(size = .., align = ..)]` states the size and alignment; a
/// compile-time assertion fails when the struct no longer has them, or when
/// the compiler put implicit padding anywhere (every field must start where
/// the one before it ends), so that C and Python lay it out the same way.
macro_rules! sample {
    (
        $(#[doc = $doc:literal])*
        #[derive($($derive:ident),* $(,)?)]
        #[type_name($tn:literal)]
        #[layout(size = $size:literal, align = $align:literal)]
        pub struct $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                $(#[column($($opt:tt)*)])?
                pub $f:ident : $t:tt,
            )*
        }
    ) => {
        $(#[doc = $doc])*
        #[derive($($derive),*)]
        #[repr(C)]
        #[cfg_attr(feature = "iceoryx2", derive(ZeroCopySend), type_name($tn))]
        pub struct $name {
            $(
                $(#[doc = $fdoc])*
                pub $f: $t,
            )*
        }

        impl $crate::declare::Described for $name {
            const LAYOUT: $crate::declare::Layout = {
                const FIELDS: &[$crate::declare::Field] = &[$(
                    $crate::declare::Field {
                        name: stringify!($f),
                        ty: <sample!(@elem $t) as $crate::declare::FieldKind>::TYPE,
                        len: sample!(@len $t),
                        offset: core::mem::offset_of!($name, $f),
                        size: core::mem::size_of::<$t>(),
                        doc: concat!($($fdoc, "\n",)*),
                        columns: sample!(@columns [$($($opt)*)?] $f $t),
                        prefix: sample!(@prefix [$($($opt)*)?]),
                    }
                ),*];
                const N: usize = $crate::declare::count_columns(FIELDS);
                const COLUMNS: [$crate::Column; N] = $crate::declare::flatten_columns::<N>(FIELDS);
                $crate::declare::Layout {
                    name: stringify!($name),
                    type_name: $tn,
                    doc: concat!($($doc, "\n",)*),
                    size: core::mem::size_of::<$name>(),
                    align: core::mem::align_of::<$name>(),
                    fields: FIELDS,
                    columns: &COLUMNS,
                }
            };

            #[allow(unused_variables)]
            fn push_values(&self, out: &mut Vec<$crate::Value>) {
                $(sample!(@push [$($($opt)*)?] self out $f $t);)*
            }
        }

        impl $crate::declare::FieldKind for $name {
            const TYPE: $crate::declare::FieldType = $crate::declare::FieldType::Struct(&<$name as $crate::declare::Described>::LAYOUT);
        }

        impl $crate::Columns for $name {
            fn columns() -> &'static [$crate::Column] {
                <$name as $crate::declare::Described>::LAYOUT.columns
            }

            fn values(&self, out: &mut Vec<$crate::Value>) {
                out.clear();
                $crate::declare::Described::push_values(self, out);
            }
        }

        const _: () = {
            use core::mem::{align_of, offset_of, size_of};
            assert!(
                size_of::<$name>() == $size,
                concat!(stringify!($name), ": size differs from #[layout(size)]; bump PROTOCOL_VERSION, fix the attribute and regenerate")
            );
            assert!(align_of::<$name>() == $align, concat!(stringify!($name), ": alignment differs from #[layout(align)]"));
            let mut end = 0;
            $(
                assert!(
                    offset_of!($name, $f) == end,
                    concat!(stringify!($name), "::", stringify!($f), ": implicit padding before this field; add an explicit #[column(padding)] field")
                );
                end += size_of::<$t>();
            )*
            assert!(end == size_of::<$name>(), concat!(stringify!($name), ": implicit padding at the end; add an explicit #[column(padding)] field"));
        };
    };

    (@elem [$e:ident; $n:literal]) => { $e };
    (@elem $e:ident) => { $e };
    (@len [$e:ident; $n:literal]) => { $n };
    (@len $e:ident) => { 1 };

    (@det) => { true };
    (@det nondeterministic) => { false };

    (@prefix [flatten(prefix = $p:literal)]) => { $p };
    (@prefix [$($opt:tt)*]) => { "" };

    (@columns [padding] $f:ident $t:tt) => { &[] };
    (@columns [flatten(prefix = $p:literal)] $f:ident $e:ident) => {{
        const INNER: &[$crate::Column] = <$e as $crate::declare::Described>::LAYOUT.columns;
        const B: usize = $crate::declare::prefixed_len($p, INNER);
        const NAMES: [u8; B] = $crate::declare::prefixed_names::<B>($p, INNER);
        const N: usize = INNER.len();
        const C: [$crate::Column; N] = $crate::declare::prefixed_columns::<N>($p, &NAMES, INNER);
        &C
    }};
    (@columns [flatten] $f:ident $e:ident) => { <$e as $crate::declare::Described>::LAYOUT.columns };
    (@columns [bool] $f:ident $e:ident) => {
        &[$crate::Column { name: stringify!($f), ty: $crate::ColumnType::Bool, deterministic: true }]
    };
    (@columns [bits($($bit:ident = $mask:expr),* $(,)?)] $f:ident $e:ident) => {
        &[
            $crate::Column { name: stringify!($f), ty: <$e as $crate::declare::Scalar>::COLUMN_TYPE, deterministic: true },
            $($crate::Column { name: stringify!($bit), ty: $crate::ColumnType::Bool, deterministic: true },)*
        ]
    };
    (@columns [$($det:ident)?] $f:ident [$e:ident; 4]) => {{
        const F: &str = stringify!($f);
        const N: usize = F.len() + 3;
        const FL: [u8; N] = $crate::declare::corner_name::<N>(F, 0);
        const FR: [u8; N] = $crate::declare::corner_name::<N>(F, 1);
        const RL: [u8; N] = $crate::declare::corner_name::<N>(F, 2);
        const RR: [u8; N] = $crate::declare::corner_name::<N>(F, 3);
        const TY: $crate::ColumnType = <$e as $crate::declare::Scalar>::COLUMN_TYPE;
        const DET: bool = sample!(@det $($det)?);
        const C: &[$crate::Column] = &[
            $crate::Column { name: $crate::declare::utf8(&FL), ty: TY, deterministic: DET },
            $crate::Column { name: $crate::declare::utf8(&FR), ty: TY, deterministic: DET },
            $crate::Column { name: $crate::declare::utf8(&RL), ty: TY, deterministic: DET },
            $crate::Column { name: $crate::declare::utf8(&RR), ty: TY, deterministic: DET },
        ];
        C
    }};
    (@columns [$($det:ident)?] $f:ident $e:ident) => {
        &[$crate::Column { name: stringify!($f), ty: <$e as $crate::declare::Scalar>::COLUMN_TYPE, deterministic: sample!(@det $($det)?) }]
    };

    (@push [padding] $s:ident $out:ident $f:ident $t:tt) => {};
    (@push [flatten $($prefix:tt)?] $s:ident $out:ident $f:ident $e:ident) => {
        $crate::declare::Described::push_values(&$s.$f, $out)
    };
    (@push [bool] $s:ident $out:ident $f:ident $e:ident) => {
        $out.push($crate::Value::Bool($s.$f != 0))
    };
    (@push [bits($($bit:ident = $mask:expr),* $(,)?)] $s:ident $out:ident $f:ident $e:ident) => {{
        $out.push($crate::declare::Scalar::value($s.$f));
        $($out.push($crate::Value::Bool($s.$f & $mask != 0));)*
    }};
    (@push [$($det:ident)?] $s:ident $out:ident $f:ident [$e:ident; 4]) => {
        for v in $s.$f {
            $out.push($crate::declare::Scalar::value(v));
        }
    };
    (@push [$($det:ident)?] $s:ident $out:ident $f:ident $e:ident) => {
        $out.push($crate::declare::Scalar::value($s.$f))
    };
}

/// One named constant of a [`ConstGroup`].
#[derive(Debug, Clone, Copy)]
pub struct Constant {
    /// The Rust name (`LINK_LOCKED`, `CURRENT`).
    pub name: &'static str,
    pub value: u64,
    pub doc: &'static str,
}

/// A group of constants, exported to C and Python as `<prefix><name>`.
#[derive(Debug, Clone, Copy)]
pub struct ConstGroup {
    /// Where the Rust constants live (`savgs_ipc_types::limit`).
    pub rust_path: &'static str,
    /// Prefix of the C (after `SAVGS_`) and Python names (`LIMIT_`).
    pub prefix: &'static str,
    pub doc: &'static str,
    pub items: &'static [Constant],
}

/// Declares `pub const`s and a [`ConstGroup`] of them named `$group`.
macro_rules! constants {
    (
        $(#[doc = $gdoc:literal])*
        pub group $group:ident at $path:literal prefix $prefix:literal {
            $(
                $(#[doc = $doc:literal])*
                pub const $n:ident : $t:ty = $v:expr;
            )*
        }
    ) => {
        $(
            $(#[doc = $doc])*
            pub const $n: $t = $v;
        )*

        $(#[doc = $gdoc])*
        pub const $group: $crate::declare::ConstGroup = $crate::declare::ConstGroup {
            rust_path: $path,
            prefix: $prefix,
            doc: concat!($($gdoc, "\n",)*),
            items: &[$($crate::declare::Constant { name: stringify!($n), value: $n as u64, doc: concat!($($doc, "\n",)*) }),*],
        };
    };
}

/// One variant of an [`EnumDesc`].
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    /// The Rust name (`DriveFL`).
    pub name: &'static str,
    pub value: u32,
    pub doc: &'static str,
}

/// A `#[repr(u32)]` enum whose values travel in u32 sample fields.
#[derive(Debug, Clone, Copy)]
pub struct EnumDesc {
    pub name: &'static str,
    pub doc: &'static str,
    pub variants: &'static [Variant],
}

/// Declares a `#[repr(u32)]` enum with `ALL`, `DESC` and `from_u32`.
macro_rules! enum_u32 {
    (
        $(#[doc = $doc:literal])*
        #[derive($($derive:ident),* $(,)?)]
        pub enum $name:ident {
            $(
                $(#[doc = $vdoc:literal])*
                $v:ident = $val:literal,
            )*
        }
    ) => {
        $(#[doc = $doc])*
        #[derive($($derive),*)]
        #[repr(u32)]
        pub enum $name {
            $(
                $(#[doc = $vdoc])*
                $v = $val,
            )*
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: &'static [$name] = &[$($name::$v),*];
            /// The declaration, for the generated C header, docs and Python module.
            pub const DESC: $crate::declare::EnumDesc = $crate::declare::EnumDesc {
                name: stringify!($name),
                doc: concat!($($doc, "\n",)*),
                variants: &[$($crate::declare::Variant { name: stringify!($v), value: $val, doc: concat!($($vdoc, "\n",)*) }),*],
            };

            pub fn from_u32(v: u32) -> Option<$name> {
                $name::ALL.iter().copied().find(|s| *s as u32 == v)
            }
        }
    };
}
