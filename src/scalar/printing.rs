//! Loss-free printing: the shortest text of an `f64` that reads back as it (`{}`'s text, from
//! ryu's digits), and the digits an MPFR float of a given precision needs.

/// Appends `x` exactly as `format!("{x}")` prints it (the shortest text that round-trips,
/// without an exponent: `0.0000001`, `1000000000000000000000`, `-0`), from ryu's shortest
/// digits (tests compare the two on millions of values): [`push_shortest_bytes`] into a
/// string.
pub fn push_shortest(out: &mut String, x: f64) {
    // SAFETY: `push_shortest_bytes` appends ASCII only, so the string stays UTF-8.
    push_shortest_bytes(unsafe { out.as_mut_vec() }, x);
}

/// Appends `x` exactly as `format!("{x}")` prints it, as bytes (the CSV's lines are bytes).
///
/// Both pick the shortest digits that read back as `x` and, of those, the closest to `x`;
/// they differ only when two such candidates are equally close (`{}` rounds the tie up, ryu
/// to even: 1394865425023536.25 prints as …536.3 and …536.2). Such an `x` is the midpoint
/// of two n-digit decimals with n ≥ 16 (their spacing must fit in one ulp, 2⁻⁵²|x|), so its
/// exact decimal expansion has at most 18 significant digits: those `x` (see
/// `short_exact_decimal`), and non-finite values, go to `{}` itself. Zeros are `0` and `-0`
/// (`{}`'s text, written directly); every other `x` is ryu's text written in place at the
/// end of `out`, then laid out as `{}` (a fifth of the CSV's numbers are exact zeros).
pub fn push_shortest_bytes(out: &mut Vec<u8>, x: f64) {
    if x == 0.0 {
        out.extend_from_slice(if x.is_sign_negative() { b"-0" } else { b"0" });
        return;
    }
    if !x.is_finite() || short_exact_decimal(x) {
        use std::io::Write;
        write!(out, "{x}").expect("writing to memory");
        return;
    }
    let start = out.len();
    out.reserve(RYU_MAX);
    // SAFETY: RYU_MAX bytes past `start` are allocated, the most `format64` writes (x is
    // finite, as it requires); the `len` bytes it reports written are initialised.
    let len = unsafe {
        let len = ryu::raw::format64(x, out.as_mut_ptr().add(start));
        out.set_len(start + len);
        len
    };
    // ryu writes `d.ddd`, `0.000ddd` or `d.ddde±x` (the exponent is at most `e-324`: an `e`
    // is in the last five bytes or nowhere). Without an exponent its text is that of `{}`
    // but for the `.0` it puts after an integer.
    let text = &out[start..];
    if !text[len.saturating_sub(5)..].contains(&b'e') {
        if text.ends_with(b".0") {
            out.truncate(start + len - 2);
        }
        return;
    }
    let mut sci = [0u8; RYU_MAX];
    sci[..len].copy_from_slice(text);
    out.truncate(start);
    push_positional(out, &sci[..len], x.is_sign_negative());
}

/// The most bytes ryu's `format64` writes.
const RYU_MAX: usize = 24;

/// Appends ryu's scientific text `text` (`-d.ddde±x`) laid out as `{}` does, without an
/// exponent: at most 309 integer digits or 324 leading zeros.
fn push_positional(out: &mut Vec<u8>, text: &[u8], negative: bool) {
    // Collect the digits and where the decimal point falls among them.
    let mut i = usize::from(text[0] == b'-');
    let mut digits = [0u8; RYU_MAX];
    let (mut n, mut int_len, mut in_fraction) = (0usize, 0i32, false);
    while i < text.len() && text[i] != b'e' {
        if text[i] == b'.' {
            in_fraction = true;
        } else {
            digits[n] = text[i];
            n += 1;
            int_len += i32::from(!in_fraction);
        }
        i += 1;
    }
    let mut exponent = 0i32;
    if i < text.len() {
        let negative = text.get(i + 1) == Some(&b'-');
        for &d in &text[i + 1 + usize::from(negative)..] {
            exponent = 10 * exponent + i32::from(d - b'0');
        }
        if negative {
            exponent = -exponent;
        }
    }
    let lead = digits[..n].iter().take_while(|&&b| b == b'0').count();
    let trail = digits[lead..n]
        .iter()
        .rev()
        .take_while(|&&b| b == b'0')
        .count();
    let digits = &digits[lead..n - trail];
    let point = int_len + exponent - lead as i32;
    let zeros = |out: &mut Vec<u8>, k: i32| out.resize(out.len() + k.max(0) as usize, b'0');
    if negative {
        out.push(b'-');
    }
    let count = digits.len() as i32;
    if digits.is_empty() {
        out.push(b'0');
    } else if point <= 0 {
        out.extend_from_slice(b"0.");
        zeros(out, -point);
        out.extend_from_slice(digits);
    } else if point >= count {
        out.extend_from_slice(digits);
        zeros(out, point - count);
    } else {
        out.extend_from_slice(&digits[..point as usize]);
        out.push(b'.');
        out.extend_from_slice(&digits[point as usize..]);
    }
}

/// Whether the exact decimal expansion of `x` may have at most 18 significant digits, the
/// only case where two shortest round-trip texts can tie (see [`push_shortest`]). With
/// x = m·2^e, m odd: for e < 0 the expansion is m·5^(−e)·10^e, whose significant digits are
/// those of m·5^(−e) (odd: no trailing zeros), fewer than 19 iff m·5^(−e) < 10^18; for e ≥ 0
/// an integer below 2^53 is its own unique shortest text, and larger ones are all sent to
/// `{}` (conservative).
fn short_exact_decimal(x: f64) -> bool {
    if x == 0.0 {
        return false;
    }
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (mut m, mut e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    let zeros = m.trailing_zeros();
    m >>= zeros;
    e += zeros as i32;
    if e >= 0 {
        return x.abs() >= 9_007_199_254_740_992.0; // 2^53
    }
    let k = (-e) as u32;
    // 5^26 > 10^18: beyond that the expansion is longer whatever m is.
    k <= 25 && u128::from(m) * 5u128.pow(k) < 1_000_000_000_000_000_000u128
}

/// Significant decimal digits that print a `bits`-bit float without loss: ⌈bits·log10 2⌉ + 1
/// (what [`crate::reference::Mp`] prints, and what [`DecimalLimits::for_bits`] reads back).
///
/// [`DecimalLimits::for_bits`]: super::DecimalLimits::for_bits
pub fn significant_digits(bits: u32) -> usize {
    // bits·log10 2 is never an integer (2^bits is no power of ten), so its ceiling is the
    // number of decimal digits of 2^bits: exact, with no rounded log10 2 to go wrong.
    let power = rug::Integer::from(1) << bits;
    power.to_string_radix(10).len() + 1
}

#[cfg(test)]
mod tests {
    use super::*;
    /// `push_shortest` against `{}` (the standard library's shortest round-trip formatting,
    /// Grisu with Dragon4 fallback: an independent implementation of the same contract).
    fn assert_prints_as_display(x: f64) {
        let mut got = String::from("a,");
        push_shortest(&mut got, x);
        assert_eq!(got, format!("a,{x}"), "bits {:#018x}", x.to_bits());
        // Appended after what `out` holds (here a prefix of ryu's maximal length).
        let mut bytes = b"-1.2345678901234567e-308,".to_vec();
        push_shortest_bytes(&mut bytes, x);
        assert_eq!(bytes, format!("-1.2345678901234567e-308,{x}").as_bytes());
    }

    #[test]
    fn shortest_text_is_that_of_display() {
        // Every magnitude: 2^20 pseudo-random bit patterns (xorshift64*, fixed seed), all
        // exponents and signs, subnormals and the largest values included.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..(1 << 20) {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            let x = f64::from_bits(state.wrapping_mul(0x2545_F491_4F6C_DD1D));
            if x.is_finite() {
                assert_prints_as_display(x);
            }
        }
        // Where the layout changes: zeros, powers of ten and their neighbours (ryu switches
        // to an exponent below 1e-5 and from 1e16), integers, the extremes.
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
        ] {
            assert_prints_as_display(x);
        }
        for k in -323..=308 {
            let p: f64 = format!("1e{k}").parse().unwrap();
            for x in [
                p,
                -p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits() - 1),
                1.5 * p,
                9.5 * p,
            ] {
                if x.is_finite() {
                    assert_prints_as_display(x);
                }
            }
        }
        // Ties between two shortest texts, and their neighbours: m·2^-k with few digits.
        for k in 1..=25u32 {
            for m in [1u64, 3, 5, 7, 11, 5_579_461_700_094_145, (1 << 53) - 1] {
                let x = m as f64 / 2f64.powi(k as i32);
                assert_prints_as_display(x);
                assert_prints_as_display(f64::from_bits(x.to_bits() + 1));
            }
        }
        // 1394865425023536.25: `{}` prints …536.3, ryu …536.2.
        assert_prints_as_display(f64::from_bits(0x4313_d27d_a8ac_08c1));
        for i in 0..100_000i64 {
            assert_prints_as_display(i as f64);
            assert_prints_as_display(i as f64 / 1000.0);
            assert_prints_as_display(((1i64 << 53) - i) as f64 * 1024.0);
        }
    }

    #[test]
    fn digits_for_common_precisions() {
        // ⌈53·0.30103⌉ + 1 = 17, the f64 round-trip count; 256 bits → ⌈77.06⌉ + 1 = 79.
        assert_eq!(significant_digits(53), 17);
        assert_eq!(significant_digits(256), 79);
        assert_eq!(significant_digits(113), 36);
    }
}
