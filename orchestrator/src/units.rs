//! Units as SSP (`ssc:Unit`/`ssc:BaseUnit`) and FMI 2.0 (`Unit`/`BaseUnit`) define them, and the
//! conversion between two units of the same dimension.

/// A unit: exponents of the SI base units plus `value_SI = factor * value + offset`.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    pub name: String,
    /// Exponents of kg, m, s, A, K, mol, cd, rad (in this order).
    pub exponents: [i32; 8],
    pub factor: f64,
    pub offset: f64,
}

/// Names of the base-unit exponent attributes, in the order of [`Unit::exponents`].
pub const BASE_UNIT_ATTRIBUTES: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// An affine map `y = factor * x + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    pub factor: f64,
    pub offset: f64,
}

impl Affine {
    pub const IDENTITY: Affine = Affine {
        factor: 1.0,
        offset: 0.0,
    };

    /// `other ∘ self`: first self, then other.
    pub fn then(self, other: Affine) -> Affine {
        Affine {
            factor: other.factor * self.factor,
            offset: other.factor * self.offset + other.offset,
        }
    }

    pub fn apply(self, x: f64) -> f64 {
        self.factor * x + self.offset
    }

    pub fn is_identity(self) -> bool {
        self == Affine::IDENTITY
    }
}

/// The conversion from a value in `from` to the same quantity in `to`, or `None` when the units
/// have different dimensions.
pub fn conversion(from: &Unit, to: &Unit) -> Option<Affine> {
    if from.exponents != to.exponents {
        return None;
    }
    // value_SI = f1 * x + o1 ; y = (value_SI - o2) / f2
    let to_si = Affine {
        factor: from.factor,
        offset: from.offset,
    };
    let from_si = Affine {
        factor: 1.0 / to.factor,
        offset: -to.offset / to.factor,
    };
    Some(to_si.then(from_si))
}

/// Parses a `BaseUnit` element's attributes (shared by SSP and FMI 2.0, same attribute names).
pub fn parse_base_unit(name: &str, base: Option<roxmltree::Node>) -> Result<Unit, String> {
    let mut unit = Unit {
        name: name.to_string(),
        exponents: [0; 8],
        factor: 1.0,
        offset: 0.0,
    };
    let Some(base) = base else {
        return Ok(unit);
    };
    for (i, attr) in BASE_UNIT_ATTRIBUTES.iter().enumerate() {
        if let Some(text) = base.attribute(*attr) {
            unit.exponents[i] = text
                .trim()
                .parse()
                .map_err(|_| format!("unit '{name}': {attr}=\"{text}\" is not an integer"))?;
        }
    }
    for (attr, slot) in [("factor", &mut unit.factor), ("offset", &mut unit.offset)] {
        if let Some(text) = base.attribute(attr) {
            *slot = crate::value::parse_xs_double(text)
                .ok_or_else(|| format!("unit '{name}': {attr}=\"{text}\" is not a number"))?;
        }
    }
    if unit.factor == 0.0 || !unit.factor.is_finite() {
        return Err(format!("unit '{name}': factor must be finite and non-zero"));
    }
    Ok(unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(name: &str, m: i32, factor: f64, offset: f64) -> Unit {
        let mut exponents = [0; 8];
        exponents[1] = m;
        Unit {
            name: name.into(),
            exponents,
            factor,
            offset,
        }
    }

    #[test]
    fn millimetre_to_metre_and_back() {
        let mm = unit("mm", 1, 1e-3, 0.0);
        let m = unit("m", 1, 1.0, 0.0);
        let c = conversion(&mm, &m).unwrap();
        assert!((c.apply(1500.0) - 1.5).abs() < 1e-12);
        let back = conversion(&m, &mm).unwrap();
        assert!((back.apply(1.5) - 1500.0).abs() < 1e-9);
    }

    #[test]
    fn offsets_are_honoured() {
        // degC: K = 1 * degC + 273.15
        let mut deg_c = unit("degC", 0, 1.0, 273.15);
        deg_c.exponents[4] = 1;
        let mut k = unit("K", 0, 1.0, 0.0);
        k.exponents[4] = 1;
        let c = conversion(&deg_c, &k).unwrap();
        assert!((c.apply(20.0) - 293.15).abs() < 1e-12);
        let back = conversion(&k, &deg_c).unwrap();
        assert!((back.apply(293.15) - 20.0).abs() < 1e-9);
    }

    #[test]
    fn different_dimensions_do_not_convert() {
        assert!(conversion(&unit("m", 1, 1.0, 0.0), &unit("m2", 2, 1.0, 0.0)).is_none());
    }
}
