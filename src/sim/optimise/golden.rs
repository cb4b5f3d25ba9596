//! The least of a function of the pulse fraction over (0, 1/2], by golden section: the needed
//! t_f^2 of thrusters and the peak capability used in orbit are both unimodal there.

/// The golden ratio's conjugate.
const G: f64 = 0.618_033_988_749_894_9;

/// The least of `f` over (0, 1/2] after `steps` golden-section steps, 1/2 itself tried (the
/// least is often there): (c, f(c)).
pub fn least_over_half(f: &dyn Fn(f64) -> f64, steps: usize) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0_f64, 0.5_f64);
    let (mut x1, mut x2) = (hi - G * (hi - lo), lo + G * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..steps {
        if f1 <= f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - G * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + G * (hi - lo);
            f2 = f(x2);
        }
    }
    let half = f(0.5);
    if half <= f1.min(f2) {
        (0.5, half)
    } else if f1 <= f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}
