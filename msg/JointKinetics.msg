# Everything the inverse dynamics used and produced at one instant, per joint.
# effort = effort_inertial + effort_velocity + effort_gravity + effort_external
Header header               # stamp: the time the values refer to
string[] name               # joint names (moving joints of the URDF)
float64[] position          # rad or m (after the low-pass, if any)
float64[] velocity          # rad/s or m/s
float64[] acceleration      # rad/s^2 or m/s^2, as used
float64[] effort            # N*m or N: parent on child about/along the axis
float64[] effort_inertial   # M(q) qdd
float64[] effort_velocity   # C(q, qd): Coriolis and centrifugal
float64[] effort_gravity    # G(q)
float64[] effort_external   # -J^T f: the part due to the measured external wrenches
float64[] power             # effort * velocity (W), positive = generation
