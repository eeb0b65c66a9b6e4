flyloc_module(NAME pipeline PUBLIC_DEPS flyloc::estimation flyloc::geodesy PRIVATE_DEPS fmt::fmt)
