//! The shape of an option: its kind, its value, what its `None` means,
//! and the row that describes it, with the builders the table is written
//! with.

use super::find;

/// What values an option takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OptionKind {
    Bool,
    /// A finite number >= 0.
    Float,
    /// A finite number of either sign (pressures).
    SignedFloat,
    /// A whole number of steps >= 0.
    Steps,
    /// One of these strings.
    Choice(&'static [&'static str]),
    /// One finite component per axis (2 or 3).
    Vector,
}

impl OptionKind {
    /// The name the Python layer dispatches on.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bool => "bool",
            Self::Float => "float",
            Self::SignedFloat => "signed_float",
            Self::Steps => "steps",
            Self::Choice(_) => "choice",
            Self::Vector => "vector",
        }
    }

    pub fn choices(self) -> &'static [&'static str] {
        match self {
            Self::Choice(c) => c,
            _ => &[],
        }
    }
}

/// An option's value. Borrowed, so the table's defaults are constants and a
/// parsed value needs no copy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value<'a> {
    None,
    Bool(bool),
    Float(f64),
    Steps(i64),
    Choice(&'a str),
    Vector(&'a [f64]),
}

/// What `None` stands for. The core never sees the filled-in defaults'
/// `None`: the Python layer replaces it before building the engine, because
/// the value depends on the dimension or on another option.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NoneMeans {
    /// None reaches the core as is: the effect is off, or the core chooses
    /// the value from the scene.
    Itself,
    /// The value follows the choice made for another option:
    /// `(choice, value)` for each of its choices.
    ByChoice { option: &'static str, values: &'static [(&'static str, f64)] },
    /// Standard gravity of this magnitude (m/s^2), along -y in 2D and -z in 3D.
    StandardGravity(f64),
}

/// One physics option.
#[derive(Clone, Copy, Debug)]
pub struct OptionSpec {
    pub name: &'static str,
    pub kind: OptionKind,
    /// Whether `None` is a valid value (see `none_means`).
    pub optional: bool,
    /// The default of `dropsph.Physics()`.
    pub default: Value<'static>,
    pub none_means: NoneMeans,
    /// SI unit, "" for dimensionless numbers, switches and choices.
    pub unit: &'static str,
    /// One line, for tables.
    pub doc: &'static str,
    /// Further sentences for the `Physics` docstring ("" if none).
    pub details: &'static str,
}

pub(super) const fn spec(
    name: &'static str,
    kind: OptionKind,
    default: Value<'static>,
    unit: &'static str,
) -> OptionSpec {
    OptionSpec { name, kind, optional: false, default, none_means: NoneMeans::Itself, unit, doc: "", details: "" }
}

impl OptionSpec {
    /// An option whose default is None.
    pub(super) const fn optional(mut self) -> Self {
        self.optional = true;
        self.default = Value::None;
        self
    }
    pub(super) const fn none_means(mut self, n: NoneMeans) -> Self {
        self.none_means = n;
        self
    }
    pub(super) const fn doc(mut self, doc: &'static str) -> Self {
        self.doc = doc;
        self
    }
    pub(super) const fn details(mut self, details: &'static str) -> Self {
        self.details = details;
        self
    }

    /// The value the core's `PhysicsConfig::default()` holds, where the
    /// `Physics()` default is a None that the Python layer fills in from
    /// another option's default. None when the fill-in needs the scene
    /// (gravity: the core has no default, the Python layer always sends it).
    pub fn core_default(&self) -> Value<'static> {
        match (self.default, self.none_means) {
            (Value::None, NoneMeans::ByChoice { option, values }) => {
                let chosen = find(option).map(|o| o.default);
                values
                    .iter()
                    .find(|(c, _)| Some(Value::Choice(c)) == chosen)
                    .map(|&(_, v)| Value::Float(v))
                    .unwrap_or(Value::None)
            }
            (v, _) => v,
        }
    }
}
