flyloc_module(NAME core PUBLIC_DEPS Eigen3::Eigen)
