flyloc_module(NAME sim PUBLIC_DEPS flyloc::geometry)
