//! The judge of contact: every link of both arms (see `graspflow_robot::collision`) against the
//! table top and the cube after every 5 ms step of the world, with no exception. The nearest any
//! link came to the table is kept, and the first part that went into the table, or any link but
//! the fingers and thumb that went into the cube, is a collision named by link, depth and time.

use crate::scene::{Placement, TABLE_X_M, TABLE_Y_M};
use graspflow_robot::collision::{arm_shape, nearest, table_top, Aabb, LinkShape};
use graspflow_robot::{Arm, ArmAngles, Pepper};

/// How far the palm may press into the cube (its soft skin) before that counts as pushing
/// through it.
pub const PALM_ON_CUBE_TOLERANCE_M: f64 = 0.002;

/// What a link hit, where and when.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    pub link: String,
    /// `table` or `cube`.
    pub obstacle: &'static str,
    pub depth_m: f64,
    /// Since the judge was reset (the trial's start).
    pub at_secs: f64,
}

/// The nearest one arm's links came to the table since the reset.
#[derive(Clone, Debug, PartialEq)]
pub struct Clearance {
    pub link: String,
    pub clearance_m: f64,
}

#[derive(Clone, Debug, Default)]
pub struct ContactJudge {
    clearance: [Option<Clearance>; 2],
    collision: [Option<Collision>; 2],
}

/// The scene's table top at height `top_z_m`, as a box in the torso frame.
pub fn table_box(top_z_m: f64) -> Aabb {
    table_top(top_z_m, TABLE_X_M, TABLE_Y_M)
}

impl ContactJudge {
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Judges `arm` at `angles` with its hand `opening`, `at_secs` into the trial.
    pub fn observe(
        &mut self,
        pepper: &Pepper,
        arm: Arm,
        (angles, opening): (&ArmAngles, f64),
        cube: Option<Placement>,
        at_secs: f64,
    ) {
        let top_z_m = cube.map_or(crate::scene::TABLE_TOP_Z_M, |c| c.table_top_z_m());
        let shape = arm_shape(pepper, arm, angles, opening);
        let side = usize::from(arm == Arm::Right);
        if let Some(near) = nearest(&shape, &table_box(top_z_m)) {
            self.record_table(side, near.link, near.clearance_m, at_secs);
        }
        if let Some(cube) = cube {
            self.record_cube(side, &shape, &cube, at_secs);
        }
    }

    fn record_table(&mut self, side: usize, link: String, clearance_m: f64, at_secs: f64) {
        let lowest = &mut self.clearance[side];
        if lowest.as_ref().is_none_or(|l| clearance_m < l.clearance_m) {
            *lowest = Some(Clearance { link: link.clone(), clearance_m });
        }
        if clearance_m < 0.0 {
            self.collide(side, Collision { link, obstacle: "table", depth_m: -clearance_m, at_secs });
        }
    }

    fn record_cube(&mut self, side: usize, shape: &[LinkShape], cube: &Placement, at_secs: f64) {
        let cube_box = Aabb { min: cube.cube_min(), max: cube.cube_max() };
        let Some(near) = nearest(shape.iter().filter(|link| !link.grips), &cube_box) else {
            return;
        };
        if near.clearance_m < -PALM_ON_CUBE_TOLERANCE_M {
            let depth_m = -near.clearance_m;
            self.collide(side, Collision { link: near.link, obstacle: "cube", depth_m, at_secs });
        }
    }

    /// Keeps the first collision, deepening it while the same link stays in the same obstacle.
    fn collide(&mut self, side: usize, hit: Collision) {
        match &mut self.collision[side] {
            Some(first) if first.link == hit.link && first.obstacle == hit.obstacle => {
                first.depth_m = first.depth_m.max(hit.depth_m);
            }
            Some(_) => {}
            slot @ None => *slot = Some(hit),
        }
    }

    pub fn clearance(&self, arm: Arm) -> Option<&Clearance> {
        self.clearance[usize::from(arm == Arm::Right)].as_ref()
    }

    pub fn collision(&self, arm: Arm) -> Option<&Collision> {
        self.collision[usize::from(arm == Arm::Right)].as_ref()
    }
}
