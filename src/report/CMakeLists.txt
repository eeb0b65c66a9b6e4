# Renders results (SVG); never runs a solver.
flyloc_module(NAME report PUBLIC_DEPS flyloc::pipeline PRIVATE_DEPS fmt::fmt)
