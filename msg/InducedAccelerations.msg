# Induced accelerations (the primer's qdd = M^-1 tau - M^-1 C - M^-1 G, split
# further): the joint accelerations each source alone causes at this state.
# Summed over sources they give the forward-dynamics acceleration.
Header header
string[] name           # joints: the rows
string[] source         # the columns: "effort:<joint>" for each joint, then
                        # "gravity", "velocity", then "wrench:<topic>" per input;
                        # with a moving base (world_frame) last "base_residual":
                        # what the six base-residual efforts (the base_residual
                        # wrench on the root link) cause together
float64[] acceleration  # row-major, len(name) x len(source):
                        # acceleration[i * len(source) + j] = qdd of joint i due to source j
