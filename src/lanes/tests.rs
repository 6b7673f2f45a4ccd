//! The lane operations of each form of [`Wide`] this processor has against `f64`, bit
//! for bit.

use crate::lanes::{LaneForm, Lanewise, Real, Wide, LANES};

fn lanes<F64x8: Wide>(v: F64x8) -> [f64; LANES] {
    let mut out = [0.0; LANES];
    v.store(&mut out);
    out
}

/// Every operation of the eight lanes gives the bits of the `f64` one, including NaN,
/// signed zeros and infinities.
#[inline(always)]
fn every_lane_operation_matches_f64_bit_for_bit<F64x8: Wide>() {
    let (lane, bits) = (F64x8::lane, F64x8::bits);
    {
        {
            {
                let specials = [
                    0.0,
                    -0.0,
                    1.5,
                    -2.25,
                    f64::INFINITY,
                    f64::NEG_INFINITY,
                    f64::NAN,
                    1e-310,
                    -3.0e300,
                    7.0,
                ];
                let same =
                    |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
                for (s, &b) in specials.iter().enumerate() {
                    let a: [f64; LANES] =
                        std::array::from_fn(|l| specials[(l + s) % specials.len()]);
                    let (va, vb) = (F64x8::load(&a), F64x8::splat(b));
                    type Binary = fn(f64, f64) -> f64;
                    let checks: [(&str, F64x8, Binary); 7] = [
                        ("add", va + vb, |x, y| x + y),
                        ("sub", va - vb, |x, y| x - y),
                        ("mul", va * vb, |x, y| x * y),
                        ("div", va / vb, |x, y| x / y),
                        ("max", va.max(vb), f64::max),
                        ("min", va.min(vb), f64::min),
                        ("copysign", va.copysign(vb), f64::copysign),
                    ];
                    for (name, got, op) in checks {
                        for (l, g) in lanes(got).into_iter().enumerate() {
                            assert!(same(g, op(a[l], b)), "{name}({}, {b}) gave {g}", a[l]);
                        }
                    }
                    let (neg, abs, sqrt) = (lanes(-va), lanes(va.abs()), lanes(va.sqrt()));
                    let (larger, smaller) = (lanes(va.larger(vb)), lanes(va.smaller(vb)));
                    for (l, &x) in a.iter().enumerate() {
                        assert!(
                            same(larger[l], if x > b { x } else { b }),
                            "larger({x}, {b})"
                        );
                        assert!(
                            same(smaller[l], if x < b { x } else { b }),
                            "smaller({x}, {b})"
                        );
                        assert!(
                            same(larger[l], Real::larger(x, b))
                                && same(smaller[l], Real::smaller(x, b))
                        );
                    }
                    let positive = lanes(va.positive_part());
                    for (l, &x) in a.iter().enumerate() {
                        assert!(
                            same(positive[l], Real::positive_part(x)),
                            "positive_part({x})"
                        );
                    }
                    // Bit for bit `if 0 > x { 0 } else { x }`: NaN and -0 pass through.
                    assert!(Real::positive_part(f64::NAN).is_nan());
                    assert_eq!(Real::positive_part(-0.0f64).to_bits(), (-0.0f64).to_bits());
                    assert_eq!(Real::positive_part(-2.0f64).to_bits(), 0.0f64.to_bits());
                    let mut stored = [0.5; LANES + 2];
                    va.store_to(&mut stored, 1);
                    assert!((0..LANES).all(|l| same(stored[l + 1], a[l])));
                    assert_eq!((stored[0], stored[LANES + 1]), (0.5, 0.5));
                    let tree = ((a[0] + a[4]) + (a[2] + a[6])) + ((a[1] + a[5]) + (a[3] + a[7]));
                    assert!(same(va.sum_tree(), tree), "sum_tree of {a:?}");
                    let first = lanes(va.map_first(|x| x * b));
                    assert!(same(first[0], a[0] * b));
                    assert!((1..LANES).all(|l| same(first[l], a[l])));
                    assert!((0..LANES).all(|l| same(lanes(F64x8::load_from(&a, 0))[l], a[l])));
                    let chosen = lanes(F64x8::select(va.lt(vb), va, vb));
                    let masks = [va.lt(vb), va.ge(vb), va.gt(vb), va.ne(vb)];
                    for l in 0..LANES {
                        assert_eq!((-a[l]).to_bits(), neg[l].to_bits());
                        assert_eq!(a[l].abs().to_bits(), abs[l].to_bits());
                        assert!(same(a[l].sqrt(), sqrt[l]), "sqrt({})", a[l]);
                        let expected = if a[l] < b { a[l] } else { b };
                        assert!(same(chosen[l], expected));
                    }
                    let expected = [
                        a.map(|x| x < b),
                        a.map(|x| x >= b),
                        a.map(|x| x > b),
                        a.map(|x| x != b),
                    ];
                    let (lt, ge) = (va.lt(vb), va.ge(vb));
                    for (l, &x) in a.iter().enumerate() {
                        assert_eq!(lane(lt | ge, l), x < b || x >= b);
                        assert_eq!(
                            lane(!lt, l),
                            x.partial_cmp(&b) != Some(std::cmp::Ordering::Less)
                        );
                        assert_eq!(lane(!lt & ge, l), x >= b);
                    }
                    for (mask, expected) in masks.into_iter().zip(expected) {
                        let got = lanes(F64x8::select(mask, F64x8::splat(1.0), F64x8::splat(0.0)));
                        assert_eq!(got, expected.map(|e| if e { 1.0 } else { 0.0 }));
                        assert!((0..LANES).all(|l| lane(mask, l) == expected[l]));
                        let expected_bits =
                            (0..LANES).fold(0u8, |b, l| b | (u8::from(expected[l]) << l));
                        assert_eq!(bits(mask), expected_bits);
                        assert_eq!(F64x8::all(mask), expected.iter().all(|&e| e));
                        assert_eq!(F64x8::none(mask), !expected.iter().any(|&e| e));
                    }
                }
            }
        }
    }
}

/// The check of one form, compiled with its instructions as the loops are.
struct Check;

impl Lanewise for Check {
    type Output = ();
    #[inline(always)]
    fn run<W: Wide>(self) {
        every_lane_operation_matches_f64_bit_for_bit::<W>()
    }
}

/// Each form this processor has, compiled with its instructions as the loops are
/// ([`LaneForm::run`]); the portable one everywhere.
#[test]
fn every_form_matches_f64_bit_for_bit() {
    let forms: Vec<LaneForm> = LaneForm::supported().collect();
    assert!(forms.contains(&LaneForm::Portable));
    for form in forms {
        form.run(Check);
    }
}

/// The forms' names parse back, the best form is supported, and `SPH1D_LANES` values
/// that name no form or a form the processor lacks are refused by name.
#[test]
fn forms_are_named_and_checked() {
    for form in LaneForm::ALL {
        assert_eq!(LaneForm::parse(form.name()), Some(form));
    }
    assert_eq!(LaneForm::parse("AVX512"), None);
    assert!(LaneForm::best().is_supported());
    assert!(LaneForm::chosen().is_supported());
    let unknown = super::LaneFormError::Unknown("wide".into()).to_string();
    assert!(unknown.contains("\"wide\"") && unknown.contains("avx512, avx2 or portable"));
    let lacking = super::LaneFormError::Unsupported(LaneForm::Avx512).to_string();
    assert!(
        lacking.contains("AVX-512F") && lacking.contains("portable"),
        "{lacking}"
    );
}
