//! Joint-space trajectory planning with the paper's cubic polynomial (its equations 1 to 3): each
//! joint goes from its start to its end angle with zero velocity at both ends,
//! `theta(t) = theta_0 + 3 (theta_f - theta_0) (t / t_f)^2 - 2 (theta_f - theta_0) (t / t_f)^3`,
//! sampled at `POINTS` instants spread uniformly over the motion.

/// Joint values per trajectory point: five arm joints and the hand.
pub const JOINTS: usize = 6;
/// Points per trajectory, start and end included.
pub const POINTS: usize = 21;

/// One trajectory point: the arm's six joint values.
pub type Point = [f64; JOINTS];

/// The cubic at normalised time `s` in [0, 1], written as a blend so both ends are exact.
pub fn cubic_at(start: f64, end: f64, s: f64) -> f64 {
    let blend = 3.0 * s * s - 2.0 * s * s * s;
    start * (1.0 - blend) + end * blend
}

/// `POINTS` points from `start` to `end`, uniformly in time.
pub fn cubic(start: &Point, end: &Point) -> [Point; POINTS] {
    std::array::from_fn(|k| {
        let s = k as f64 / (POINTS - 1) as f64;
        std::array::from_fn(|j| cubic_at(start[j], end[j], s))
    })
}
