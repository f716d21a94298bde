//! The simulated world as viewers draw it: the table, the cube and its red mark as
//! `visualization_msgs/Marker`s in the torso frame. Simulation only, like `/sim/scene`: a viewer
//! may show where the cube truly is; no robot-side node subscribes to it.

use graspflow_robot::collision::TABLE_TOP_THICKNESS_M;
use graspflow_schemas::builtin_interfaces::Time;
use graspflow_schemas::geometry_msgs::{Point, Pose, Vector3};
use graspflow_schemas::std_msgs::{ColorRGBA, Header};
use graspflow_schemas::visualization_msgs::{Marker, MARKER_ADD, MARKER_CUBE, MARKER_DELETE};
use graspflow_sim::scene::{Placement, CUBE_SIDE_M, MARK_SIDE_M, TABLE_TOP_Z_M, TABLE_X_M, TABLE_Y_M};

const MARK_THICKNESS_M: f64 = 0.001;

/// The table (at the cube's table height, else the demonstrations'), then the cube and its mark
/// (deleted when no cube is placed).
pub fn scene_markers(cube: Option<Placement>, stamp: Time) -> [Marker; 3] {
    let table_top_z_m = cube.map_or(TABLE_TOP_Z_M, |cube| cube.table_top_z_m());
    let table_centre = Point {
        x: (TABLE_X_M.0 + TABLE_X_M.1) / 2.0,
        y: (TABLE_Y_M.0 + TABLE_Y_M.1) / 2.0,
        z: table_top_z_m - TABLE_TOP_THICKNESS_M / 2.0,
    };
    let table_size =
        Vector3 { x: TABLE_X_M.1 - TABLE_X_M.0, y: TABLE_Y_M.1 - TABLE_Y_M.0, z: TABLE_TOP_THICKNESS_M };
    let table = box_marker(("table", 0), table_centre, table_size, ColorRGBA::new(0.1, 0.1, 0.1, 1.0), stamp);
    let Some(cube) = cube else {
        return [table, deleted(("cube", 0), stamp), deleted(("cube", 1), stamp)];
    };
    let centre = cube.cube_centre();
    let body = Point { x: centre.x, y: centre.y, z: centre.z };
    let side = Vector3 { x: CUBE_SIDE_M, y: CUBE_SIDE_M, z: CUBE_SIDE_M };
    let top = cube.mark_centre();
    let mark = Point { x: top.x, y: top.y, z: top.z + MARK_THICKNESS_M / 2.0 };
    let mark_size = Vector3 { x: MARK_SIDE_M, y: MARK_SIDE_M, z: MARK_THICKNESS_M };
    [
        table,
        box_marker(("cube", 0), body, side, ColorRGBA::new(0.85, 0.85, 0.8, 1.0), stamp),
        box_marker(("cube", 1), mark, mark_size, ColorRGBA::new(0.9, 0.05, 0.05, 1.0), stamp),
    ]
}

fn box_marker((ns, id): (&str, i32), centre: Point, size: Vector3, color: ColorRGBA, stamp: Time) -> Marker {
    Marker {
        header: Header::new(stamp, "torso"),
        ns: ns.into(),
        id,
        marker_type: MARKER_CUBE,
        action: MARKER_ADD,
        pose: Pose { position: centre, ..Default::default() },
        scale: size,
        color,
        ..Default::default()
    }
}

fn deleted((ns, id): (&str, i32), stamp: Time) -> Marker {
    Marker {
        header: Header::new(stamp, "torso"),
        ns: ns.into(),
        id,
        action: MARKER_DELETE,
        ..Default::default()
    }
}
