//! Unit symbols to SI base-unit exponents for UnitDefinitions. A symbol is a product of factors
//! joined by `.`, optionally `/` one denominator product; a factor is a base or derived symbol
//! with an integer power (`m2`, `s-1`) or a parenthesised product with a power (`(N.m)2`). "1" is
//! dimensionless. Models write units as text; the layer derives their definitions, so a model
//! needs no table of its own.

/// Exponents of [kg, m, s, A, K, mol, cd, rad].
pub type Exponents = [i32; 8];

/// The base units of FMI 2.0 UnitDefinitions, in [`Exponents`] order.
pub const BASE: [&str; 8] = ["kg", "m", "s", "A", "K", "mol", "cd", "rad"];

/// Derived symbols besides the base units.
const DERIVED: &[(&str, Exponents)] = &[
    ("N", [1, 1, -2, 0, 0, 0, 0, 0]),
    ("J", [1, 2, -2, 0, 0, 0, 0, 0]),
    ("W", [1, 2, -3, 0, 0, 0, 0, 0]),
    ("Pa", [1, -1, -2, 0, 0, 0, 0, 0]),
    ("Hz", [0, 0, -1, 0, 0, 0, 0, 0]),
    ("V", [1, 2, -3, -1, 0, 0, 0, 0]),
    ("g", [1, 0, 0, 0, 0, 0, 0, 0]),
];

fn add(a: &mut Exponents, b: &Exponents, k: i32) {
    for (x, y) in a.iter_mut().zip(b) {
        *x += k * y;
    }
}

/// A symbol with its trailing integer power: ("m", 2) from "m2".
fn split_power(s: &str) -> Option<(&str, i32)> {
    let digits = s
        .char_indices()
        .find(|(_, c)| c.is_ascii_digit() || *c == '-')
        .map_or(s.len(), |(i, _)| i);
    let (sym, pow) = s.split_at(digits);
    let pow = if pow.is_empty() { 1 } else { pow.parse().ok()? };
    Some((sym, pow))
}

fn product(s: &str) -> Option<Exponents> {
    let mut out = [0; 8];
    let mut rest = s;
    while !rest.is_empty() {
        let (factor, power, tail) = if let Some(inner) = rest.strip_prefix('(') {
            let close = inner.find(')')?;
            let after = &inner[close + 1..];
            let end = after.find('.').unwrap_or(after.len());
            let pow = if end == 0 {
                1
            } else {
                after[..end].parse().ok()?
            };
            (product(&inner[..close])?, pow, &after[end..])
        } else {
            let end = rest.find('.').unwrap_or(rest.len());
            let (sym, pow) = match &rest[..end] {
                "1" => ("1", 1),
                text => split_power(text)?,
            };
            (symbol(sym)?, pow, &rest[end..])
        };
        add(&mut out, &factor, power);
        rest = tail.strip_prefix('.').unwrap_or(tail);
        if tail.starts_with('.') && rest.is_empty() {
            return None;
        }
    }
    Some(out)
}

fn symbol(sym: &str) -> Option<Exponents> {
    if sym == "1" {
        return Some([0; 8]);
    }
    if let Some(i) = BASE.iter().position(|b| *b == sym) {
        let mut e = [0; 8];
        e[i] = 1;
        return Some(e);
    }
    DERIVED.iter().find(|(n, _)| *n == sym).map(|(_, e)| *e)
}

/// The exponents of a unit symbol, or None when it does not parse.
pub fn exponents(unit: &str) -> Option<Exponents> {
    if unit.is_empty() || unit.contains(' ') {
        return None;
    }
    let (num, den) = match unit.split_once('/') {
        Some((n, d)) if !d.contains('/') => (n, Some(d)),
        Some(_) => return None,
        None => (unit, None),
    };
    let mut e = product(num)?;
    if let Some(d) = den {
        add(&mut e, &product(d)?, -1);
    }
    Some(e)
}

#[cfg(test)]
mod tests {
    use super::exponents;

    #[test]
    fn symbols_parse_to_their_base_exponents() {
        assert_eq!(exponents("1"), Some([0; 8]));
        assert_eq!(exponents("N"), Some([1, 1, -2, 0, 0, 0, 0, 0]));
        assert_eq!(exponents("m2/s3"), Some([0, 2, -3, 0, 0, 0, 0, 0]));
        assert_eq!(exponents("N.s2/m2"), Some([1, -1, 0, 0, 0, 0, 0, 0]));
        assert_eq!(exponents("1/N2"), Some([-2, -2, 4, 0, 0, 0, 0, 0]));
        assert_eq!(exponents("kg.m2"), Some([1, 2, 0, 0, 0, 0, 0, 0]));
        assert_eq!(exponents("N.m.s/rad"), Some([1, 2, -1, 0, 0, 0, 0, -1]));
        assert_eq!(exponents("1/(N.m)2"), Some([-2, -4, 4, 0, 0, 0, 0, 0]));
        assert_eq!(exponents("rad/(N.m)2"), Some([-2, -4, 4, 0, 0, 0, 0, 1]));
        assert_eq!(exponents("s6/rad4"), Some([0, 0, 6, 0, 0, 0, 0, -4]));
        assert_eq!(exponents("Hz"), exponents("1/s"));
        for bad in ["", "furlong", "m/s/s", "m..s", "m.", "(m", "m s"] {
            assert_eq!(exponents(bad), None, "{bad}");
        }
    }
}
