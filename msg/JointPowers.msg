# Joint powers of the inverse-dynamics efforts: power = effort * velocity per
# joint (W), positive = generation
# (concentric), negative = absorption (eccentric).
Header header      # stamp: the time the values refer to (see README: delay)
string[] name      # joint names, as in joint_efforts
float64[] power
