flyloc_module(NAME pipeline PUBLIC_DEPS flyloc::estimation flyloc::geodesy flyloc::tracking
              PRIVATE_DEPS flyloc::detection fmt::fmt)
