//! The bottom camera's view of the scene: a ray per pixel through the distorted pinhole model,
//! supersampled where materials meet, simple Lambert shading, seeded lighting gain and sensor
//! noise. Alongside each frame it reports the ground truth: where the mark's 3D centre projects.

use crate::camera::Intrinsics;
use crate::rng::Rng;
use crate::scene::{Placement, MARK_SIDE_M, TABLE_TOP_Z_M, TABLE_X_M, TABLE_Y_M};
use graspflow_robot::Pepper;
use nalgebra::{Isometry3, Point2, Point3, Vector3};

/// Sub-pixel samples per axis at material edges.
const EDGE_SAMPLES: usize = 4;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    /// Scales every colour (1 = nominal).
    pub gain: f64,
    /// Standard deviation of the additive sensor noise, in 8-bit steps.
    pub noise_std: f64,
}

impl Default for Lighting {
    fn default() -> Self {
        Self { gain: 1.0, noise_std: 0.0 }
    }
}

/// One rendered 320x240 rgb8 frame and what is true about it.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
    /// Where the mark's centre projects (pixels from the top-left; OpenCV convention), if it is
    /// in front of the camera and inside the image.
    pub mark_centre_px: Option<Point2<f64>>,
    /// The centroid of the image region the mark covers (pixels, exact to the edge supersampling):
    /// what a detector should find. Under perspective and lens distortion it sits up to about
    /// half a pixel from `mark_centre_px`.
    pub mark_centroid_px: Option<Point2<f64>>,
    /// How many pixels the mark covers (fractions counted).
    pub mark_area_px: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Material {
    Background,
    Table,
    Cube(usize),
    Mark,
}

#[derive(Debug)]
pub struct Renderer {
    pepper: Pepper,
    intrinsics: Intrinsics,
    /// The optical-frame ray of every pixel centre: undistortion is iterative, so done once.
    pixel_rays: Vec<Vector3<f64>>,
}

struct View<'a> {
    intrinsics: &'a Intrinsics,
    pixel_rays: &'a [Vector3<f64>],
    torso_from_camera: Isometry3<f64>,
    cube: Option<Placement>,
}

impl Renderer {
    pub fn new(pepper: Pepper, intrinsics: Intrinsics) -> Self {
        let (w, h) = (intrinsics.width as usize, intrinsics.height as usize);
        let pixel_rays =
            (0..w * h).map(|i| intrinsics.ray(Point2::new((i % w) as f64, (i / w) as f64))).collect();
        Self { pepper, intrinsics, pixel_rays }
    }

    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// Where a torso-frame point appears for this head orientation.
    pub fn project(
        &self,
        head_yaw_rad: f64,
        head_pitch_rad: f64,
        torso_from_point: &Point3<f64>,
    ) -> Option<Point2<f64>> {
        let camera_from_torso = self.pepper.torso_from_camera(head_yaw_rad, head_pitch_rad).inverse();
        self.intrinsics.project(&(camera_from_torso * torso_from_point))
    }

    pub fn render(
        &self,
        head_yaw_rad: f64,
        head_pitch_rad: f64,
        cube: Option<Placement>,
        lighting: &Lighting,
        seed: u64,
    ) -> Frame {
        let view = View {
            intrinsics: &self.intrinsics,
            pixel_rays: &self.pixel_rays,
            torso_from_camera: self.pepper.torso_from_camera(head_yaw_rad, head_pitch_rad),
            cube,
        };
        let (w, h) = (self.intrinsics.width as usize, self.intrinsics.height as usize);
        let materials: Vec<Material> = view.pixel_rays.iter().map(|ray| view.trace_ray(ray)).collect();
        let mut noise = Rng::new(seed);
        let mut rgb = Vec::with_capacity(w * h * 3);
        let (mut mark_area_px, mut mark_moment) = (0.0, Vector3::zeros());
        for i in 0..w * h {
            let centre = Point2::new((i % w) as f64, (i / w) as f64);
            let (colour, mark) = if is_edge(&materials, w, h, i) {
                view.supersample(centre)
            } else {
                let inside = f64::from(u8::from(materials[i] == Material::Mark));
                (shade(materials[i]), Vector3::new(centre.x, centre.y, 1.0) * inside)
            };
            mark_area_px += mark.z;
            mark_moment += mark;
            for channel in colour {
                let value = channel * lighting.gain * 255.0 + noise.gaussian() * lighting.noise_std;
                rgb.push(value.round().clamp(0.0, 255.0) as u8);
            }
        }
        let mark_centre_px = cube
            .and_then(|c| self.project(head_yaw_rad, head_pitch_rad, &c.mark_centre()))
            .filter(|p| p.x >= -0.5 && p.y >= -0.5 && p.x < w as f64 - 0.5 && p.y < h as f64 - 0.5);
        let mark_centroid_px = (mark_area_px > 0.0)
            .then(|| Point2::new(mark_moment.x / mark_area_px, mark_moment.y / mark_area_px));
        Frame { width: w as u32, height: h as u32, rgb, mark_centre_px, mark_centroid_px, mark_area_px }
    }
}

fn is_edge(materials: &[Material], w: usize, h: usize, i: usize) -> bool {
    let (x, y) = (i % w, i / w);
    let here = materials[i];
    let neighbours = [
        (x > 0).then(|| i - 1),
        (x + 1 < w).then(|| i + 1),
        (y > 0).then(|| i - w),
        (y + 1 < h).then(|| i + w),
    ];
    neighbours.into_iter().flatten().any(|j| materials[j] != here)
}

impl View<'_> {
    fn trace(&self, pixel: Point2<f64>) -> Material {
        self.trace_ray(&self.intrinsics.ray(pixel))
    }

    fn trace_ray(&self, camera_ray: &Vector3<f64>) -> Material {
        let direction = self.torso_from_camera.rotation * camera_ray;
        let origin = Point3::from(self.torso_from_camera.translation.vector);
        let cube_hit = self.cube.as_ref().and_then(|cube| hit_cube(cube, &origin, &direction));
        if let Some(material) = cube_hit {
            return material;
        }
        if direction.z < 0.0 {
            let table_z = self.cube.as_ref().map_or(TABLE_TOP_Z_M, Placement::table_top_z_m);
            let t = (table_z - origin.z) / direction.z;
            let p = origin + direction * t;
            if (TABLE_X_M.0..=TABLE_X_M.1).contains(&p.x) && (TABLE_Y_M.0..=TABLE_Y_M.1).contains(&p.y) {
                return Material::Table;
            }
        }
        Material::Background
    }

    /// The mean colour of `EDGE_SAMPLES`^2 samples within the pixel, and the mark's share of
    /// them as (x moment, y moment, coverage).
    fn supersample(&self, centre: Point2<f64>) -> ([f64; 3], Vector3<f64>) {
        let n = EDGE_SAMPLES as f64;
        let mut colour = [0.0; 3];
        let mut mark = Vector3::zeros();
        for sy in 0..EDGE_SAMPLES {
            for sx in 0..EDGE_SAMPLES {
                let offset = |s: usize| (s as f64 + 0.5) / n - 0.5;
                let sample = Point2::new(centre.x + offset(sx), centre.y + offset(sy));
                let material = self.trace(sample);
                let c = shade(material);
                (0..3).for_each(|k| colour[k] += c[k] / (n * n));
                if material == Material::Mark {
                    mark += Vector3::new(sample.x, sample.y, 1.0) / (n * n);
                }
            }
        }
        (colour, mark)
    }
}

const NORMALS: [Vector3<f64>; 6] = [
    Vector3::new(-1.0, 0.0, 0.0),
    Vector3::new(1.0, 0.0, 0.0),
    Vector3::new(0.0, -1.0, 0.0),
    Vector3::new(0.0, 1.0, 0.0),
    Vector3::new(0.0, 0.0, -1.0),
    Vector3::new(0.0, 0.0, 1.0),
];

/// Slab test; the face the ray enters by tells which face (and whether the mark) it sees.
fn hit_cube(cube: &Placement, origin: &Point3<f64>, direction: &Vector3<f64>) -> Option<Material> {
    let (lo, hi) = (cube.cube_min(), cube.cube_max());
    let (mut t_near, mut t_far, mut face) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for axis in 0..3 {
        if direction[axis].abs() < 1e-12 {
            if origin[axis] < lo[axis] || origin[axis] > hi[axis] {
                return None;
            }
            continue;
        }
        let (t0, t1) =
            ((lo[axis] - origin[axis]) / direction[axis], (hi[axis] - origin[axis]) / direction[axis]);
        let (enter, exit, enter_face) = if t0 < t1 { (t0, t1, axis * 2) } else { (t1, t0, axis * 2 + 1) };
        if enter > t_near {
            t_near = enter;
            face = enter_face;
        }
        t_far = t_far.min(exit);
    }
    if t_near > t_far || t_near <= 0.0 {
        return None;
    }
    let p = origin + direction * t_near;
    let centre = cube.mark_centre();
    let on_mark = face == 5
        && (p.x - centre.x).abs() <= MARK_SIDE_M / 2.0
        && (p.y - centre.y).abs() <= MARK_SIDE_M / 2.0;
    Some(if on_mark { Material::Mark } else { Material::Cube(face) })
}

fn shade(material: Material) -> [f64; 3] {
    let light = Vector3::new(0.3, 0.2, 1.0).normalize();
    let lambert = |normal: &Vector3<f64>| 0.35 + 0.65 * normal.dot(&light).max(0.0);
    match material {
        Material::Background => [0.55, 0.58, 0.62],
        Material::Table => [0.03, 0.03, 0.035],
        Material::Cube(face) => [0.85, 0.83, 0.78].map(|c| c * lambert(&NORMALS[face])),
        Material::Mark => [0.78, 0.06, 0.05].map(|c| c * lambert(&NORMALS[5])),
    }
}
