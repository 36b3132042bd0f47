# jk_simulator parameters loaded on top of config/sim_leg3.yaml by
# launch/demo.launch with moving_hip:=true (scripts/demo.sh): the hip rises
# and falls as a walking pelvis does (4.9 cm peak to peak, twice per stride;
# data/leg3_hip_fourier.csv, scripts/make_sim_trajectory.py says how it is
# made), in the frame `world`. The ground, the plate and gravity stay where
# config/sim_leg3.yaml puts them, now in `world`; world -> hip goes out on
# /tf at every step.
base_trajectory: $(find joint_kinetics)/data/leg3_hip_fourier.csv
world_frame: world
