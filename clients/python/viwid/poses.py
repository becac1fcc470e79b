"""Small helpers between plain numbers and viwid.v1 poses."""


def make_odometry(t_ns, x, y, z=0.0, qx=0.0, qy=0.0, qz=0.0, qw=1.0, source=None):
    """A viwid.v1.Odometry: odom <- body at sensor time t_ns (int nanoseconds)."""
    from viwid.v1 import sensors_pb2
    o = sensors_pb2.Odometry(timestamp_ns=int(t_ns))
    o.pose.position.x, o.pose.position.y, o.pose.position.z = x, y, z
    q = o.pose.orientation
    q.x, q.y, q.z, q.w = qx, qy, qz, qw
    if source is not None:
        o.source = source
    return o


def pose_to_tuple(pose):
    """(x, y, z, qx, qy, qz, qw) of a viwid.v1.Pose."""
    p, q = pose.position, pose.orientation
    return (p.x, p.y, p.z, q.x, q.y, q.z, q.w)
