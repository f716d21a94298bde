//! The paper's scene in the torso frame (x forward, y left, z up; metres): a black workbench whose
//! top is 0.83 m above the floor (the floor is 0.820 m below the torso origin), a 3.5 cm cube with
//! a red mark on its top face, and 24 marked positions on a 5 cm grid in front of the robot.

use nalgebra::{Point3, Vector3};

/// Table top height in the torso frame: 0.83 m above a floor 0.820 m below the torso.
pub const TABLE_TOP_Z_M: f64 = 0.83 - 0.820;
pub const CUBE_SIDE_M: f64 = 0.035;
/// How far above the cube's centre the hand point grasps it (see [`Placement::grasp_point`]).
pub const GRASP_ABOVE_CENTRE_M: f64 = 0.008;
/// Side of the square red mark centred on the cube's top face.
pub const MARK_SIDE_M: f64 = 0.02;
/// The table's extent: x from the robot's side outwards, y across.
pub const TABLE_X_M: (f64, f64) = (0.12, 0.70);
pub const TABLE_Y_M: (f64, f64) = (-0.50, 0.50);

/// Where the cube stands: the centre of its bottom face on the table, torso frame, and how much
/// higher than the demonstrations' table that table is (the paper's named limitation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub x_m: f64,
    pub y_m: f64,
    pub table_offset_m: f64,
}

impl Placement {
    /// On the demonstrations' table.
    pub fn at(x_m: f64, y_m: f64) -> Self {
        Self { x_m, y_m, table_offset_m: 0.0 }
    }

    /// The top of the table the cube stands on, torso frame.
    pub fn table_top_z_m(&self) -> f64 {
        TABLE_TOP_Z_M + self.table_offset_m
    }

    pub fn cube_centre(&self) -> Point3<f64> {
        Point3::new(self.x_m, self.y_m, self.table_top_z_m() + CUBE_SIDE_M / 2.0)
    }

    /// Where a hand grasps the cube: `GRASP_ABOVE_CENTRE_M` above its centre, so that the fingers,
    /// closed round its middle, stay clear of the table.
    pub fn grasp_point(&self) -> Point3<f64> {
        self.cube_centre() + Vector3::new(0.0, 0.0, GRASP_ABOVE_CENTRE_M)
    }

    pub fn mark_centre(&self) -> Point3<f64> {
        Point3::new(self.x_m, self.y_m, self.table_top_z_m() + CUBE_SIDE_M)
    }

    pub fn cube_min(&self) -> Point3<f64> {
        self.cube_centre() - Vector3::repeat(CUBE_SIDE_M / 2.0)
    }

    pub fn cube_max(&self) -> Point3<f64> {
        self.cube_centre() + Vector3::repeat(CUBE_SIDE_M / 2.0)
    }
}

/// The 24 marked positions on a 5 cm grid: 2 rows (x 0.225, 0.275 m) by 12 columns (y -0.275 ..
/// 0.275 m, none on the centre line). Pepper's short arms reach the table top only between about
/// x 0.21 and 0.30 m, and at the near edge only with the elbow on its anti-collision limit; the
/// rows keep every demonstration inside that band with the elbow off its limit, as a person
/// marking a real workbench would. Row-major, nearest row first, from the right (-y) to the left.
pub fn marked_positions() -> Vec<Placement> {
    let rows = (0..2).map(|r| 0.225 + 0.05 * f64::from(r));
    let columns = (-6..6).map(|c| 0.025 + 0.05 * f64::from(c));
    rows.flat_map(|x_m| columns.clone().map(move |y_m| Placement::at(x_m, y_m))).collect()
}

/// Where random placements are drawn: the band the marked positions span, x in `REACH_X_M` and
/// |y| in `REACH_ABS_Y_M`, on either side.
pub const REACH_X_M: (f64, f64) = (0.225, 0.275);
pub const REACH_ABS_Y_M: (f64, f64) = (0.025, 0.275);
