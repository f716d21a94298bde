//! The paper's scene in the torso frame (x forward, y left, z up; metres): a black workbench whose
//! top is 0.83 m above the floor (the floor is 0.820 m below the torso origin), a 3.5 cm cube with
//! a red mark on its top face, and 24 marked positions on a 5 cm grid in front of the robot.

use nalgebra::{Point3, Vector3};

/// Table top height in the torso frame: 0.83 m above a floor 0.820 m below the torso.
pub const TABLE_TOP_Z_M: f64 = 0.83 - 0.820;
pub const CUBE_SIDE_M: f64 = 0.035;
/// Side of the square red mark centred on the cube's top face.
pub const MARK_SIDE_M: f64 = 0.02;
/// The table's extent: x from the robot's side outwards, y across.
pub const TABLE_X_M: (f64, f64) = (0.12, 0.70);
pub const TABLE_Y_M: (f64, f64) = (-0.50, 0.50);

/// Where the cube stands: the centre of its bottom face on the table, torso frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub x_m: f64,
    pub y_m: f64,
}

impl Placement {
    pub fn cube_centre(&self) -> Point3<f64> {
        Point3::new(self.x_m, self.y_m, TABLE_TOP_Z_M + CUBE_SIDE_M / 2.0)
    }

    pub fn mark_centre(&self) -> Point3<f64> {
        Point3::new(self.x_m, self.y_m, TABLE_TOP_Z_M + CUBE_SIDE_M)
    }

    pub fn cube_min(&self) -> Point3<f64> {
        self.cube_centre() - Vector3::repeat(CUBE_SIDE_M / 2.0)
    }

    pub fn cube_max(&self) -> Point3<f64> {
        self.cube_centre() + Vector3::repeat(CUBE_SIDE_M / 2.0)
    }
}

/// The 24 marked positions on a 5 cm grid: 3 rows (x 0.20, 0.25, 0.30 m) by 8 columns (y -0.20 ..
/// 0.20 m without the centre column, which the far row's hands cannot reach past the torso and
/// where either arm could be used). Row-major, nearest row first, from the right (-y) to the left.
pub fn marked_positions() -> Vec<Placement> {
    let rows = (0..3).map(|r| 0.20 + 0.05 * f64::from(r));
    let columns = (-4..=4).filter(|c| *c != 0).map(|c| 0.05 * f64::from(c));
    rows.flat_map(|x_m| columns.clone().map(move |y_m| Placement { x_m, y_m })).collect()
}

/// Where random placements are drawn: the band the marked positions span, x in `REACH_X_M` and
/// |y| in `REACH_ABS_Y_M`, on either side.
pub const REACH_X_M: (f64, f64) = (0.20, 0.30);
pub const REACH_ABS_Y_M: (f64, f64) = (0.05, 0.20);
