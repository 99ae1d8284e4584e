//! The reference and the metrics called on arrays from code, without a renderer: a 1 m box
//! 0.5 m above a 6 m ground under a point light of radius 0.2 m; the surface points are a
//! grid on the ground (positions and normals as arrays), the visibility to score is a guess
//! made in closed form (the box's hard shadow, the light taken as a point), and penumbra's
//! tracer gives the truth for the same points, hard and area:
//!
//! ```sh
//! cargo run --release --example score-arrays
//! ```

use penumbra::glam::{Mat4, Vec3};
use penumbra::{Light, LightKind, Mesh, Tracer, score_zones};

/// Grid points per side.
const N: usize = 200;

fn main() {
    // The occluder's triangles in world space: a unit cube lifted to y in [0.5, 1.5].
    let cube = Mesh::cuboid(Vec3::ONE, 1);
    let lift = Mat4::from_translation(Vec3::new(0.0, 1.0, 0.0));
    let triangles: Vec<[Vec3; 3]> = cube
        .triangles()
        .map(|t| t.map(|v| lift.transform_point3(v)))
        .collect();
    let tracer = Tracer::new(&triangles);
    let light = Light {
        kind: LightKind::Point,
        position_ws: Vec3::new(0.3, 4.0, 0.2),
        direction_ws: Vec3::NEG_Y,
        radius: 0.2,
        angular_radius_deg: 0.0,
        cone_angle_deg: 0.0,
        intensity: 1.0,
        color: Vec3::ONE,
    };
    // The surface arrays: points on the ground y = 0 over [-3, 3]², facing up.
    let positions: Vec<Vec3> = (0..N * N)
        .map(|i| {
            let (x, z) = ((i % N) as f32 + 0.5, (i / N) as f32 + 0.5);
            Vec3::new(x / N as f32 * 6.0 - 3.0, 0.0, z / N as f32 * 6.0 - 3.0)
        })
        .collect();
    let normals = vec![Vec3::Y; positions.len()];
    // The visibility to score: the box's top face projected from the light's centre onto the
    // ground (a hard shadow, blind to the penumbra and to the box's sides).
    let guess: Vec<f32> = positions
        .iter()
        .map(|&p| {
            let d = light.position_ws - p;
            let t = 1.5 / d.y;
            let q = p + d * t;
            if q.x.abs() <= 0.5 && q.z.abs() <= 0.5 {
                0.0
            } else {
                1.0
            }
        })
        .collect();
    // The truth at the same points: one ray to the centre, and the emitter's visible share.
    let hard: Vec<f32> = positions
        .iter()
        .zip(&normals)
        .map(|(&p, &n)| tracer.hard_visibility(&light, p, n))
        .collect();
    let area: Vec<f32> = positions
        .iter()
        .zip(&normals)
        .enumerate()
        .map(|(i, (&p, &n))| tracer.area_visibility(&light, p, n, 256, i as u64))
        .collect();
    let mask = vec![true; positions.len()];
    let against_hard = score_zones(&guess, &hard, None, &mask, 1, 0);
    let against_area = score_zones(&guess, &area, Some(&hard), &mask, 1, 0);
    println!(
        "{} ground points; {} in the hard shadow, {} in the area light's penumbra",
        positions.len(),
        hard.iter().filter(|&&v| v < 0.5).count(),
        area.iter().filter(|&&v| v > 0.0 && v < 1.0).count()
    );
    println!(
        "against the hard truth: wrong {:.3} %, MAE {:.4}",
        against_hard.wrong_pct, against_hard.mae
    );
    println!(
        "against the area truth: wrong {:.3} %, MAE {:.4}, penumbra MAE {:.4}",
        against_area.wrong_pct,
        against_area.mae,
        against_area.penumbra_mae.unwrap_or(f64::NAN)
    );
    println!(
        "{}",
        serde_json::to_string(&against_area).unwrap_or_default()
    );
}
