flyloc_module(NAME estimation PUBLIC_DEPS flyloc::geometry PRIVATE_DEPS fmt::fmt Boost::headers)
