//! Shortest round-trip decimals, fast: the same bytes as Rust's `{x}` and `{x:e}`.
//!
//! The CSV outputs write millions of numbers (a 600 s run at 1 kHz: 29 million), and Rust's
//! formatting machinery (Grisu with a Dragon fallback, then the `Formatter`'s padding) cost
//! most of writing them. Here the digits come from `zmij` (Schubfach, the shortest digits that
//! read back to the same bits and, among those, the nearest, as Rust's), and are laid out in
//! Rust's two forms: positional like `{x}` (`0.001234`, `1`, `-0`, `NaN`, `inf`) and scientific
//! like `{x:e}` (`1.4617991701357344e-30`, `1e15`). Where the two shortest candidates are
//! equally near (an exact tie, possible only for values of at most 18 significant decimal
//! digits) zmij and Rust round differently, so a tie is written by `format!` itself. A test
//! compares both forms against `format!` on random bit patterns, on short decimals and on the
//! edge cases, so the files are byte-for-byte what `{x}` wrote.

use std::io::Write;

/// The shortest decimal digits of a finite x ≠ 0: |x| = 0.d₁d₂…dₙ × 10^point, d₁ ≠ 0, dₙ ≠ 0.
struct Digits {
    negative: bool,
    digits: [u8; 24],
    len: usize,
    point: i32,
}

impl Digits {
    fn of(x: f64) -> Digits {
        let mut buf = zmij::Buffer::new();
        let s = buf.format_finite(x).as_bytes();
        let (negative, s) = match s.split_first() {
            Some((b'-', rest)) => (true, rest),
            _ => (false, s),
        };
        let (mantissa, exp) = match s.iter().position(|&c| c == b'e' || c == b'E') {
            Some(i) => (&s[..i], parse_exponent(&s[i + 1..])),
            None => (s, 0),
        };
        // zmij writes `d.ddd` (`e±x` after it), `ddd.ddd` or `0.000ddd`: copy the digits
        // around the point, leading zeros only move it
        let (int, frac) = match mantissa.iter().position(|&c| c == b'.') {
            Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
            None => (mantissa, &mantissa[mantissa.len()..]),
        };
        let mut d = Digits {
            negative,
            digits: [0; 24],
            len: 0,
            point: 0,
        };
        if int == b"0" {
            let lead = frac.iter().take_while(|&&c| c == b'0').count();
            let rest = &frac[lead..];
            d.digits[..rest.len()].copy_from_slice(rest);
            d.len = rest.len();
            d.point = exp - lead as i32;
        } else {
            d.digits[..int.len()].copy_from_slice(int);
            d.digits[int.len()..int.len() + frac.len()].copy_from_slice(frac);
            d.len = int.len() + frac.len();
            d.point = int.len() as i32 + exp;
        }
        while d.len > 1 && d.digits[d.len - 1] == b'0' {
            d.len -= 1;
        }
        d
    }

    /// Whether |x| lies exactly halfway between these digits and their neighbour in the last
    /// place (|x| = (10·D + 5)·10^q, D the digits as an integer). Both neighbours then read back
    /// to x, and zmij and Rust may pick different ones (zmij the even one, Rust the upper one:
    /// `1658206780088562.3` for 0x43179085685d83c9, zmij `…562.2`). It needs an exact binary
    /// value with at most 18 significant decimal digits, so large or short-mantissa values only.
    fn is_tie(&self, x: f64) -> bool {
        // |x| = m·2^e with m odd
        let (m, e) = odd_form(x);
        let q = self.point - self.len as i32 - 1;
        // (10·D + 5)·10^q = (10·D + 5)·5^q·2^q: an odd number times 2^q, so e = q (the common
        // way out, before any arithmetic on the digits)
        if e != q {
            return false;
        }
        let digits = self.digits[..self.len]
            .iter()
            .fold(0u128, |v, &c| v * 10 + u128::from(c - b'0'));
        let half = digits * 10 + 5;
        let power = |k: u32| 5u128.checked_pow(k);
        if q >= 0 {
            power(q as u32)
                .and_then(|p| half.checked_mul(p))
                .is_some_and(|v| v == u128::from(m))
        } else {
            power(q.unsigned_abs())
                .and_then(|p| u128::from(m).checked_mul(p))
                .is_some_and(|v| v == half)
        }
    }
}

/// The exponent after the `e` of zmij's output (`-7`, `+30`, `15`).
fn parse_exponent(s: &[u8]) -> i32 {
    let (sign, digits) = match s.split_first() {
        Some((b'-', rest)) => (-1, rest),
        Some((b'+', rest)) => (1, rest),
        _ => (1, s),
    };
    sign * digits
        .iter()
        .fold(0i32, |e, &c| e * 10 + i32::from(c - b'0'))
}

/// The binary exponent e of |x| = m·2^e with m odd (x finite, ≠ 0), and m.
fn odd_form(x: f64) -> (u64, i32) {
    let bits = x.to_bits() & !(1u64 << 63);
    let (exp_bits, frac) = ((bits >> 52) as i32, bits & ((1u64 << 52) - 1));
    let (m, e) = if exp_bits == 0 {
        (frac, -1074)
    } else {
        (frac | (1u64 << 52), exp_bits - 1075)
    };
    let tz = m.trailing_zeros();
    (m >> tz, e + tz as i32)
}

/// No tie is possible ([`Digits::is_tie`]): it needs m·5^(−q) = 10·D + 5 < 10^18 with e = q,
/// so e ≥ −25 (5^26 > 10^18). Most values of a simulation have 53 significant bits and
/// e < −25 (|x| < 2^27).
fn cannot_tie(x: f64) -> bool {
    odd_form(x).1 < -25
}

/// zmij's text of x when it is already Rust's positional `{x}`: zmij writes decimal exponents
/// −5..=15 positionally, as Rust does, but integers with a `.0` Rust leaves out.
fn positional(buf: &mut zmij::Buffer, x: f64) -> Option<&[u8]> {
    let s = buf.format_finite(x).as_bytes();
    if s.contains(&b'e') {
        return None;
    }
    Some(s.strip_suffix(b".0").unwrap_or(s))
}

/// Write `x` as `write!(w, "{x}")` does (positional, shortest round-trip digits).
pub fn write_display(w: &mut impl Write, x: f64) -> std::io::Result<()> {
    if !x.is_finite() || x == 0.0 {
        return special(w, x);
    }
    if cannot_tie(x) {
        let mut buf = zmij::Buffer::new();
        if let Some(s) = positional(&mut buf, x) {
            return w.write_all(s);
        }
    }
    let d = Digits::of(x);
    if d.is_tie(x) {
        return write!(w, "{x}");
    }
    // sign, digits and point in a small buffer; long runs of zeros from a static one
    const ZEROS: [u8; 32] = [b'0'; 32];
    let zeros = |w: &mut dyn Write, mut n: usize| -> std::io::Result<()> {
        while n > 0 {
            let k = n.min(ZEROS.len());
            w.write_all(&ZEROS[..k])?;
            n -= k;
        }
        Ok(())
    };
    let sign: &[u8] = if d.negative { b"-" } else { b"" };
    let digits = &d.digits[..d.len];
    if d.point <= 0 {
        // 0.000ddd
        w.write_all(sign)?;
        w.write_all(b"0.")?;
        zeros(w, d.point.unsigned_abs() as usize)?;
        w.write_all(digits)
    } else if d.point as usize >= d.len {
        // ddd000, no point
        w.write_all(sign)?;
        w.write_all(digits)?;
        zeros(w, d.point as usize - d.len)
    } else {
        let mut out = [0u8; 32];
        let (int, frac) = digits.split_at(d.point as usize);
        let n = sign.len() + int.len();
        out[..sign.len()].copy_from_slice(sign);
        out[sign.len()..n].copy_from_slice(int);
        out[n] = b'.';
        out[n + 1..n + 1 + frac.len()].copy_from_slice(frac);
        w.write_all(&out[..n + 1 + frac.len()])
    }
}

/// Write `x` as `write!(w, "{x:e}")` does (d.ddde±x, shortest round-trip digits).
pub fn write_exponential(w: &mut impl Write, x: f64) -> std::io::Result<()> {
    if !x.is_finite() {
        return special(w, x);
    }
    if x == 0.0 {
        return w.write_all(if x.is_sign_negative() {
            b"-0e0"
        } else {
            b"0e0"
        });
    }
    if cannot_tie(x) {
        // zmij's scientific form is Rust's but for the `+` of a positive exponent
        let mut buf = zmij::Buffer::new();
        let s = buf.format_finite(x).as_bytes();
        if let Some(i) = s.iter().position(|&c| c == b'e') {
            w.write_all(&s[..=i])?;
            let rest = &s[i + 1..];
            return w.write_all(rest.strip_prefix(b"+").unwrap_or(rest));
        }
    }
    let d = Digits::of(x);
    if d.is_tie(x) {
        return write!(w, "{x:e}");
    }
    let mut out = [0u8; 32];
    let mut n = 0;
    let mut put = |c: u8| {
        out[n] = c;
        n += 1;
    };
    if d.negative {
        put(b'-');
    }
    put(d.digits[0]);
    if d.len > 1 {
        put(b'.');
        d.digits[1..d.len].iter().for_each(|&c| put(c));
    }
    put(b'e');
    let e = d.point - 1;
    if e < 0 {
        put(b'-');
    }
    let mut e = e.unsigned_abs();
    let mut rev = [0u8; 4];
    let mut k = 0;
    loop {
        rev[k] = b'0' + (e % 10) as u8;
        k += 1;
        e /= 10;
        if e == 0 {
            break;
        }
    }
    rev[..k].iter().rev().for_each(|&c| put(c));
    w.write_all(&out[..n])
}

/// Zero, infinities and NaN as `{x}` writes them.
fn special(w: &mut impl Write, x: f64) -> std::io::Result<()> {
    w.write_all(if x.is_nan() {
        b"NaN"
    } else if x == f64::INFINITY {
        b"inf"
    } else if x == f64::NEG_INFINITY {
        b"-inf"
    } else if x.is_sign_negative() {
        b"-0"
    } else {
        b"0"
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn both(x: f64) -> (String, String) {
        let mut a = Vec::new();
        write_display(&mut a, x).unwrap();
        let mut b = Vec::new();
        write_exponential(&mut b, x).unwrap();
        (String::from_utf8(a).unwrap(), String::from_utf8(b).unwrap())
    }

    fn check(x: f64) {
        let (d, e) = both(x);
        assert_eq!(d, format!("{x}"), "{{}} of {:#x}", x.to_bits());
        assert_eq!(e, format!("{x:e}"), "{{:e}} of {:#x}", x.to_bits());
    }

    #[test]
    fn the_edge_cases_are_written_as_rust_writes_them() {
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.5,
            10.0,
            100.0,
            1e-4,
            9.99e-5,
            123456.789,
            1e15,
            1e16,
            1e21,
            1e22,
            1e23,
            1.4617991701357344e-30,
            -3.5e244,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            0.3,
            2.0f64.powi(60),
            9007199254740993.0,
            // an exact tie between two 17-digit candidates
            f64::from_bits(0x4317_9085_685d_83c9),
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            check(x);
        }
    }

    #[test]
    fn random_bit_patterns_are_written_as_rust_writes_them() {
        // every exponent, random mantissas: a xorshift sequence of bit patterns, and the
        // decimal-looking values of simulations (k·10⁻ⁿ) whose shortest digits are short
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            check(f64::from_bits(s));
        }
        for k in 0..20_000 {
            check(f64::from(k) * 1e-3);
            check(f64::from(k) * 0.1 - 7.0);
            // few significant bits: exact ties between short candidates are possible
            check(f64::from(k) / 1024.0 + 2f64.powi(40));
            check((f64::from(k) + 0.25) * 2f64.powi(45));
        }
    }
}
