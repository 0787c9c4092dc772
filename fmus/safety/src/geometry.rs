//! Exact distances between the primitive volumes of the clearance check, closed form, no
//! allocation: a capsule (the points within a radius of a segment; a sphere is a capsule of zero
//! length) against another capsule, an oriented box and a half-space (the floor). All positions
//! in one common frame (the world), in m.
//!
//! Each function returns the signed separation `distance(core) − radii`: positive when the
//! volumes are apart, the exact Euclidean gap; negative when they overlap, then the exact
//! penetration depth as long as the cores (segment, box) do not touch, and −radius once they do.

use rigid_body::nalgebra::{Matrix3, Vector3};

/// Squared lengths below this (m²) make a segment a point: its direction is not defined.
const DEGENERATE_M2: f64 = 1e-24;

/// The points within `radius_m` of the segment `a_m`–`b_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capsule {
    pub a_m: Vector3<f64>,
    pub b_m: Vector3<f64>,
    pub radius_m: f64,
}

/// An oriented box: centre, axes (columns of `rotation`, box frame to the common frame) and
/// half edge lengths along them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedBox {
    pub center_m: Vector3<f64>,
    pub rotation: Matrix3<f64>,
    pub half_size_m: Vector3<f64>,
}

/// The half-space z ≤ `z_m` (the floor and everything under it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorBelow {
    pub z_m: f64,
}

/// Closest point parameter in [0, 1] of the segment a + t·d to the point p.
#[inline]
fn closest_parameter(a: &Vector3<f64>, d: &Vector3<f64>, p: &Vector3<f64>) -> f64 {
    let dd = d.norm_squared();
    if dd <= DEGENERATE_M2 {
        0.0
    } else {
        ((p - a).dot(d) / dd).clamp(0.0, 1.0)
    }
}

/// Squared distance from the point `p` to the segment a–b (m²).
#[inline]
pub fn point_segment_squared(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = b - a;
    let t = closest_parameter(a, &d, p);
    (a + d * t - p).norm_squared()
}

/// Squared distance between the segments p1–q1 and p2–q2 (m²).
///
/// The minimum of a convex function over the parameter square [0, 1]² lies either inside it,
/// where it is the closest points of the two lines, or on its border, where one parameter is 0 or
/// 1: a point–segment distance. Taking the smallest of the four border cases and the interior
/// candidate (when the lines are not parallel and it falls inside) is exact and stays so for
/// parallel and degenerate segments, where the interior formula is ill-conditioned.
pub fn segment_segment_squared(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    let mut best = point_segment_squared(p1, p2, q2)
        .min(point_segment_squared(q1, p2, q2))
        .min(point_segment_squared(p2, p1, q1))
        .min(point_segment_squared(q2, p1, q1));
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let b = d1.dot(&d2);
    let denominator = a * e - b * b;
    // Relative to a·e: the sine² of the angle between the lines.
    if a > DEGENERATE_M2 && e > DEGENERATE_M2 && denominator > 1e-14 * a * e {
        let c = d1.dot(&r);
        let f = d2.dot(&r);
        let s = (b * f - c * e) / denominator;
        let t = (a * f - b * c) / denominator;
        if (0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t) {
            best = best.min((p1 + d1 * s - (p2 + d2 * t)).norm_squared());
        }
    }
    best
}

/// Capsule–capsule signed separation (m).
pub fn capsule_capsule(c1: &Capsule, c2: &Capsule) -> f64 {
    segment_segment_squared(&c1.a_m, &c1.b_m, &c2.a_m, &c2.b_m).sqrt() - c1.radius_m - c2.radius_m
}

/// Squared distance from a point in box coordinates to the box (m²).
#[inline]
pub fn point_box_squared_local(p: &Vector3<f64>, h: &Vector3<f64>) -> f64 {
    let mut s = 0.0;
    for i in 0..3 {
        let excess = p[i].abs() - h[i];
        if excess > 0.0 {
            s += excess * excess;
        }
    }
    s
}

/// Inserts `t` into the sorted `values[..n]` (n < 8).
#[inline]
fn insert_sorted(values: &mut [f64; 8], n: usize, t: f64) {
    let mut k = n;
    while k > 0 && values[k - 1] > t {
        values[k] = values[k - 1];
        k -= 1;
    }
    values[k] = t;
}

/// Squared distance between the segment a–b and the box (m²), closed form.
///
/// In box coordinates the squared distance of the point a + t·d is Σᵢ max(0, |xᵢ(t)| − hᵢ)²:
/// convex, and a single quadratic between the (at most six) parameters where a coordinate
/// crosses a face plane ±hᵢ. On each such interval the quadratic's minimum is found in closed
/// form and evaluated exactly; the smallest over the intervals is the distance.
pub fn segment_box_squared(a: &Vector3<f64>, b: &Vector3<f64>, obb: &OrientedBox) -> f64 {
    let rt = obb.rotation.transpose();
    let a = rt * (a - obb.center_m);
    let b = rt * (b - obb.center_m);
    let d = b - a;
    let h = &obb.half_size_m;
    // Interval borders: 0, 1 and every crossing inside (0, 1); sorted by insertion (≤ 8 values).
    let mut borders = [0.0f64; 8];
    borders[1] = 1.0;
    let mut n = 2;
    for i in 0..3 {
        if d[i] != 0.0 {
            for face in [-h[i], h[i]] {
                let t = (face - a[i]) / d[i];
                if t > 0.0 && t < 1.0 {
                    insert_sorted(&mut borders, n, t);
                    n += 1;
                }
            }
        }
    }
    let mut best = point_box_squared_local(&a, h).min(point_box_squared_local(&b, h));
    for k in 0..n - 1 {
        let (t0, t1) = (borders[k], borders[k + 1]);
        if t1 <= t0 {
            continue;
        }
        // Which side of each slab the segment is on inside this interval decides the quadratic
        // Σ (xᵢ(t) − fᵢ)² over the coordinates outside their slab, fᵢ the face they are beyond.
        let mid = a + d * (0.5 * (t0 + t1));
        let (mut quadratic, mut linear) = (0.0, 0.0);
        for i in 0..3 {
            let face = if mid[i] > h[i] {
                h[i]
            } else if mid[i] < -h[i] {
                -h[i]
            } else {
                continue;
            };
            quadratic += d[i] * d[i];
            linear += d[i] * (a[i] - face);
        }
        let t = if quadratic > 0.0 {
            (-linear / quadratic).clamp(t0, t1)
        } else {
            t0
        };
        best = best.min(point_box_squared_local(&(a + d * t), h));
    }
    best
}

/// Capsule–box signed separation (m).
pub fn capsule_box(c: &Capsule, obb: &OrientedBox) -> f64 {
    segment_box_squared(&c.a_m, &c.b_m, obb).sqrt() - c.radius_m
}

/// Capsule–floor signed separation (m): the lower end's height above the floor minus the radius.
pub fn capsule_floor(c: &Capsule, floor: &FloorBelow) -> f64 {
    c.a_m.z.min(c.b_m.z) - floor.z_m - c.radius_m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn capsule(a: Vector3<f64>, b: Vector3<f64>, r: f64) -> Capsule {
        Capsule {
            a_m: a,
            b_m: b,
            radius_m: r,
        }
    }

    // Hand-checked cases; exact in binary except where noted, so the tolerance is rounding of
    // numbers of order 1 m.
    const EXACT: f64 = 1e-14;

    #[test]
    fn crossing_segments_meet_at_their_interiors() {
        let c1 = capsule(v(-1.0, 0.0, 0.0), v(1.0, 0.0, 0.0), 0.1);
        let c2 = capsule(v(0.3, -1.0, 0.5), v(0.3, 1.0, 0.5), 0.2);
        assert!((capsule_capsule(&c1, &c2) - 0.2).abs() < EXACT);
    }

    #[test]
    fn parallel_and_degenerate_segments() {
        let c1 = capsule(v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), 0.0);
        let overlapping = capsule(v(0.5, 0.3, 0.0), v(2.0, 0.3, 0.0), 0.0);
        assert!((capsule_capsule(&c1, &overlapping) - 0.3).abs() < EXACT);
        let beyond = capsule(v(1.5, 0.4, 0.0), v(3.0, 0.4, 0.0), 0.0);
        assert!((capsule_capsule(&c1, &beyond) - 0.5f64.hypot(0.4)).abs() < EXACT);
        let sphere = capsule(v(-0.3, 0.4, 0.0), v(-0.3, 0.4, 0.0), 0.1);
        assert!((capsule_capsule(&c1, &sphere) - 0.4).abs() < EXACT);
    }

    #[test]
    fn box_faces_edges_and_corners() {
        let obb = OrientedBox {
            center_m: v(0.0, 0.0, 0.0),
            rotation: Matrix3::identity(),
            half_size_m: v(1.0, 0.5, 0.25),
        };
        // Above the top face, parallel to it.
        let c = capsule(v(-2.0, 0.0, 1.0), v(2.0, 0.0, 1.0), 0.1);
        assert!((capsule_box(&c, &obb) - 0.65).abs() < EXACT);
        // A segment passing an edge diagonally: closest to the edge x = 1, z = 0.25.
        let c = capsule(v(2.0, -1.0, 0.25 + 1.0), v(2.0, 1.0, 0.25 + 1.0), 0.0);
        assert!((capsule_box(&c, &obb) - 2f64.sqrt()).abs() < EXACT);
        // Through the box: the cores meet.
        let c = capsule(v(-3.0, 0.1, 0.0), v(3.0, 0.1, 0.0), 0.2);
        assert!((capsule_box(&c, &obb) + 0.2).abs() < EXACT);
        // A rotated box (45° about z): its corner at x = √(1² + 0.5²)... checked against the
        // same box with the segment rotated back instead.
        let (s, co) = (0.6f64.sin(), 0.6f64.cos());
        let rot = Matrix3::new(co, -s, 0.0, s, co, 0.0, 0.0, 0.0, 1.0);
        let rotated = OrientedBox {
            rotation: rot,
            center_m: v(0.2, -0.1, 0.3),
            ..obb
        };
        let c_local = capsule(v(1.7, 0.9, -0.6), v(-0.4, 1.3, 0.9), 0.05);
        let to_world = |p: Vector3<f64>| rot * p + rotated.center_m;
        let c_world = capsule(to_world(c_local.a_m), to_world(c_local.b_m), 0.05);
        assert!((capsule_box(&c_world, &rotated) - capsule_box(&c_local, &obb)).abs() < 1e-12);
    }

    #[test]
    fn floor_takes_the_lower_end() {
        let c = capsule(v(0.0, 0.0, 0.5), v(0.3, 0.0, 0.2), 0.05);
        assert!((capsule_floor(&c, &FloorBelow { z_m: 0.1 }) - 0.05).abs() < EXACT);
    }

    #[test]
    fn box_distance_matches_dense_sampling() {
        // The closed form against the minimum over 20001 points of the segment: the sampled
        // value is an upper bound within (step · |d|)² of the truth for this smooth convex function.
        let obb = OrientedBox {
            center_m: v(0.1, 0.2, -0.1),
            rotation: Matrix3::new(0.8, -0.6, 0.0, 0.6, 0.8, 0.0, 0.0, 0.0, 1.0),
            half_size_m: v(0.4, 0.3, 0.2),
        };
        let (a, b) = (v(-1.0, 1.2, 0.9), v(1.3, -0.4, 0.5));
        let exact = segment_box_squared(&a, &b, &obb);
        let rt = obb.rotation.transpose();
        let sampled = (0..=20_000)
            .map(|k| {
                let p = a + (b - a) * (k as f64 / 20_000.0);
                point_box_squared_local(&(rt * (p - obb.center_m)), &obb.half_size_m)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            exact <= sampled + 1e-15 && sampled - exact < 1e-7,
            "{exact} {sampled}"
        );
    }
}
