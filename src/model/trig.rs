//! Sine and cosine for joint angles, the most called functions of a physics step (every joint
//! turns every step, in the engine, the reward and the reference pose): fdlibm's polynomial
//! kernels on a quarter turn after a two-part reduction by π/2, inlined. Within 1 ulp of
//! libm for the angles joints take (tested); libm itself past |x| = 64.

use nalgebra::{Quaternion, Unit, UnitQuaternion, Vector3};

/// The rotation by `angle` about the unit `axis` (as `UnitQuaternion::from_axis_angle`).
#[inline]
pub fn turn(axis: &Unit<Vector3<f64>>, angle: f64) -> UnitQuaternion<f64> {
    let (s, c) = sin_cos(0.5 * angle);
    UnitQuaternion::new_unchecked(Quaternion::from_parts(c, axis.into_inner() * s))
}

/// π/2 in two parts: the first 33 bits, so `k · PIO2_HI` is exact for the `k` used here.
const PIO2_HI: f64 = 1.570_796_326_734_125_6;
const PIO2_LO: f64 = 6.077_100_506_506_192e-11;
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // NaN and large angles go to libm.
    if x.is_nan() || x.abs() > 64.0 {
        return x.sin_cos();
    }
    // Nearest integer, halves away from zero (a conversion, not a libm call).
    let k = (x * TWO_OVER_PI + 0.5f64.copysign(x)) as i64 as f64;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin on [−π/4, π/4] (fdlibm's `__kernel_sin` coefficients).
#[inline]
fn kernel_sin(x: f64) -> f64 {
    const S: [f64; 6] = [
        -1.666_666_666_666_663_2e-1,
        8.333_333_333_322_49e-3,
        -1.984_126_982_985_795e-4,
        2.755_731_370_707_006_8e-6,
        -2.505_076_025_340_686_3e-8,
        1.589_690_995_211_55e-10,
    ];
    let z = x * x;
    let r = S[1] + z * (S[2] + z * (S[3] + z * (S[4] + z * S[5])));
    x + z * x * (S[0] + z * r)
}

/// cos on [−π/4, π/4] (fdlibm's `__kernel_cos` coefficients and its compensated `1 − z/2`).
#[inline]
fn kernel_cos(x: f64) -> f64 {
    const C: [f64; 6] = [
        4.166_666_666_666_66e-2,
        -1.388_888_888_887_411e-3,
        2.480_158_728_947_673e-5,
        -2.755_731_435_139_066_3e-7,
        2.087_572_321_298_175e-9,
        -1.135_964_755_778_819_5e-11,
    ];
    let z = x * x;
    let r = z * (C[0] + z * (C[1] + z * (C[2] + z * (C[3] + z * (C[4] + z * C[5])))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place of the larger of the two.
    fn ulps(a: f64, b: f64) -> f64 {
        let scale = f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        (a - b).abs() / scale
    }

    #[test]
    fn within_one_ulp_of_libm_for_joint_angles() {
        let (mut worst_abs, mut worst_ulp) = (0.0f64, 0.0f64);
        let n = 400_000;
        for i in 0..=n {
            let x = -64.0 + 128.0 * i as f64 / n as f64;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst_abs = worst_abs.max((s - s0).abs()).max((c - c0).abs());
            // Relative error where the value is not near a zero (there the reduction's
            // absolute error, ~1e-24, is what counts).
            for (v, v0) in [(s, s0), (c, c0)] {
                if v0.abs() > 1e-3 {
                    worst_ulp = worst_ulp.max(ulps(v, v0));
                }
            }
        }
        assert!(worst_abs <= f64::EPSILON, "absolute {worst_abs:e}");
        assert!(worst_ulp <= 1.0, "{worst_ulp} ulp");
    }

    #[test]
    fn a_turn_is_the_axis_angle_rotation() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        let axis = Unit::new_unchecked(axis);
        for angle in [-3.0, -0.7, 0.0, 0.2, 1.5, 6.0] {
            let a = turn(&axis, angle);
            let b = UnitQuaternion::from_axis_angle(&axis, angle);
            assert!(a.angle_to(&b) < 1e-15 && (a.norm() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn exact_where_libm_is_and_libm_outside_the_range() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert_eq!(sin_cos(1e-300).0, 1e-300);
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        assert_eq!(sin_cos(1e6), 1e6f64.sin_cos());
        assert_eq!(sin_cos(-100.0), (-100f64).sin_cos());
    }
}
