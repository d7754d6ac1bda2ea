"""The ROS 2 message definitions (``.msg``) of the types the MCAP export writes, field for field as in ROS 2
Humble and later (``common_interfaces``, ``rcl_interfaces``, ``geometry2``; the layouts are the same in every
release since Humble), with the comments left out, and their concatenated form as rosbag2 records it in a
``ros2msg`` schema: the type's own text, then ``=====...`` / ``MSG: pkg/Type`` and the text of each type it
uses, directly or not, once each.
"""

from __future__ import annotations

import re

MESSAGES: dict[str, str] = {
    "builtin_interfaces/Time": "int32 sec\nuint32 nanosec\n",
    "builtin_interfaces/Duration": "int32 sec\nuint32 nanosec\n",
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id\n",
    "std_msgs/ColorRGBA": "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
    "rosgraph_msgs/Clock": "builtin_interfaces/Time clock\n",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Point32": "float32 x\nfloat32 y\nfloat32 z\n",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z\n",
    "geometry_msgs/Quaternion": "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n",
    "geometry_msgs/Pose": "Point position\nQuaternion orientation\n",
    "geometry_msgs/PoseStamped": "std_msgs/Header header\nPose pose\n",
    "geometry_msgs/PointStamped": "std_msgs/Header header\nPoint point\n",
    "geometry_msgs/Twist": "Vector3 linear\nVector3 angular\n",
    "geometry_msgs/Transform": "Vector3 translation\nQuaternion rotation\n",
    "geometry_msgs/TransformStamped": "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
    "geometry_msgs/Polygon": "Point32[] points\n",
    "geometry_msgs/PolygonStamped": "std_msgs/Header header\nPolygon polygon\n",
    "geometry_msgs/PoseWithCovariance": "Pose pose\nfloat64[36] covariance\n",
    "geometry_msgs/TwistWithCovariance": "Twist twist\nfloat64[36] covariance\n",
    "nav_msgs/Odometry": (
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\n"
        "geometry_msgs/TwistWithCovariance twist\n"
    ),
    "nav_msgs/Path": "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
    "sensor_msgs/LaserScan": (
        "std_msgs/Header header\nfloat32 angle_min\nfloat32 angle_max\nfloat32 angle_increment\n"
        "float32 time_increment\nfloat32 scan_time\nfloat32 range_min\nfloat32 range_max\nfloat32[] ranges\n"
        "float32[] intensities\n"
    ),
    "sensor_msgs/CompressedImage": "std_msgs/Header header\nstring format\nuint8[] data\n",
    "tf2_msgs/TFMessage": "geometry_msgs/TransformStamped[] transforms\n",
    "visualization_msgs/UVCoordinate": "float32 u\nfloat32 v\n",
    "visualization_msgs/MeshFile": "string filename\nuint8[] data\n",
    "visualization_msgs/Marker": (
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\n"
        "int32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\n"
        "int32 TRIANGLE_LIST=11\nint32 ARROW_STRIP=12\n"
        "int32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n"
        "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\n"
        "geometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\n"
        "bool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\n"
        "sensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\n"
        "MeshFile mesh_file\nbool mesh_use_embedded_materials\n"
    ),
    "visualization_msgs/MarkerArray": "Marker[] markers\n",
}
"""Each type's definition by its name ``pkg/Type``; a field type without a package is of the same package."""

PRIMITIVES = frozenset(
    "bool byte char float32 float64 int8 uint8 int16 uint16 int32 uint32 int64 uint64 string wstring".split()
)

SEPARATOR = "=" * 80
"""The line between the definitions of a concatenated definition."""


def schema_name(name: str) -> str:
    """The full type name rosbag2 records as a schema's name: ``pkg/msg/Type`` for ``pkg/Type``."""
    package, _, type_ = name.partition("/")
    return f"{package}/msg/{type_}"


def uses(name: str) -> list[str]:
    """The types (``pkg/Type``) the fields of ``name`` have, in the order of the fields, once each."""
    package = name.partition("/")[0]
    found: list[str] = []
    for line in MESSAGES[name].splitlines():
        base = re.sub(r"\[[^\]]*\]$", "", line.split()[0])
        if base in PRIMITIVES:
            continue
        full = base if "/" in base else f"{package}/{base}"
        if full not in found:
            found.append(full)
    return found


def definition(name: str) -> str:
    """The concatenated ``ros2msg`` definition of ``name`` (``pkg/Type``): its own text, then each type it uses,
    depth first, after a separator line and a ``MSG: pkg/Type`` line."""
    order: list[str] = []

    def visit(current: str) -> None:
        for used in uses(current):
            if used not in order:
                order.append(used)
                visit(used)

    visit(name)
    parts = [MESSAGES[name]] + [f"{SEPARATOR}\nMSG: {used}\n{MESSAGES[used]}" for used in order]
    return "".join(parts)
