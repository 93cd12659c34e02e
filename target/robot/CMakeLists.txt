# The arm model: URDF parsing at configuration time, allocation-free kinematics, Jacobian,
# gravity torques and a configuration-time IK.
imp_library(imp_robot SOURCES robot_model.cpp DEPS imp_protocol Eigen3::Eigen
            PRIVATE_DEPS tinyxml2::tinyxml2)
