flyloc_module(NAME tracking PUBLIC_DEPS flyloc::core PRIVATE_DEPS fmt::fmt)
