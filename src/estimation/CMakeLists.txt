flyloc_module(NAME estimation PUBLIC_DEPS flyloc::geometry)
