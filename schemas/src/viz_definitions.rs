//! The `.msg` texts of the standard ROS 2 and Foxglove types that viewers need to draw a scene
//! (transforms, camera calibration, markers, image annotations), field for field as ROS 2 Humble
//! and `foxglove_msgs` define them, so that Foxglove and ROS 2 tools decode what graspflow writes.

macro_rules! string_msg {
    () => {
        "string data\n"
    };
}
macro_rules! color_rgba_msg {
    () => {
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n"
    };
}
macro_rules! vector3_msg {
    () => {
        "float64 x\nfloat64 y\nfloat64 z\n"
    };
}
macro_rules! quaternion_msg {
    () => {
        "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
    };
}
macro_rules! pose_msg {
    () => {
        "Point position\nQuaternion orientation\n"
    };
}
macro_rules! pose_stamped_msg {
    () => {
        "std_msgs/Header header\nPose pose\n"
    };
}
macro_rules! transform_msg {
    () => {
        "Vector3 translation\nQuaternion rotation\n"
    };
}
macro_rules! transform_stamped_msg {
    () => {
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"
    };
}
macro_rules! tf_message_msg {
    () => {
        "geometry_msgs/TransformStamped[] transforms\n"
    };
}
macro_rules! region_of_interest_msg {
    () => {
        "uint32 x_offset\nuint32 y_offset\nuint32 height\nuint32 width\nbool do_rectify\n"
    };
}
macro_rules! camera_info_msg {
    () => {
        "\
std_msgs/Header header
uint32 height
uint32 width
string distortion_model
float64[] d
float64[9] k
float64[9] r
float64[12] p
uint32 binning_x
uint32 binning_y
RegionOfInterest roi
"
    };
}
macro_rules! compressed_image_msg {
    () => {
        "std_msgs/Header header\nstring format\nuint8[] data\n"
    };
}
macro_rules! uv_coordinate_msg {
    () => {
        "float32 u\nfloat32 v\n"
    };
}
macro_rules! mesh_file_msg {
    () => {
        "string filename\nuint8[] data\n"
    };
}
macro_rules! marker_msg {
    () => {
        "\
int32 ARROW=0
int32 CUBE=1
int32 SPHERE=2
int32 CYLINDER=3
int32 LINE_STRIP=4
int32 LINE_LIST=5
int32 CUBE_LIST=6
int32 SPHERE_LIST=7
int32 POINTS=8
int32 TEXT_VIEW_FACING=9
int32 MESH_RESOURCE=10
int32 TRIANGLE_LIST=11
int32 ADD=0
int32 MODIFY=0
int32 DELETE=2
int32 DELETEALL=3
std_msgs/Header header
string ns
int32 id
int32 type
int32 action
geometry_msgs/Pose pose
geometry_msgs/Vector3 scale
std_msgs/ColorRGBA color
builtin_interfaces/Duration lifetime
bool frame_locked
geometry_msgs/Point[] points
std_msgs/ColorRGBA[] colors
string texture_resource
sensor_msgs/CompressedImage texture
UVCoordinate[] uv_coordinates
string text
string mesh_resource
MeshFile mesh_file
bool mesh_use_embedded_materials
"
    };
}
macro_rules! point2_msg {
    () => {
        "float64 x\nfloat64 y\n"
    };
}
macro_rules! color_msg {
    () => {
        "float64 r\nfloat64 g\nfloat64 b\nfloat64 a\n"
    };
}
macro_rules! circle_annotation_msg {
    () => {
        "\
builtin_interfaces/Time timestamp
foxglove_msgs/Point2 position
float64 diameter
float64 thickness
foxglove_msgs/Color fill_color
foxglove_msgs/Color outline_color
"
    };
}
macro_rules! points_annotation_msg {
    () => {
        "\
uint8 UNKNOWN=0
uint8 POINTS=1
uint8 LINE_LOOP=2
uint8 LINE_STRIP=3
uint8 LINE_LIST=4
builtin_interfaces/Time timestamp
uint8 type
foxglove_msgs/Point2[] points
foxglove_msgs/Color outline_color
foxglove_msgs/Color[] outline_colors
foxglove_msgs/Color fill_color
float64 thickness
"
    };
}
macro_rules! text_annotation_msg {
    () => {
        "\
builtin_interfaces/Time timestamp
foxglove_msgs/Point2 position
string text
float64 font_size
foxglove_msgs/Color text_color
foxglove_msgs/Color background_color
"
    };
}
macro_rules! image_annotations_msg {
    () => {
        "\
foxglove_msgs/CircleAnnotation[] circles
foxglove_msgs/PointsAnnotation[] points
foxglove_msgs/TextAnnotation[] texts
"
    };
}
