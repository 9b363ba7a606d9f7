# Oscillator pieces shared by the built-in plugins (linked into each, statically).
wheg_library(cpg SOURCES src/cpg.cpp PUBLIC_DEPS controller_api)
# Inside a plugin these symbols stay private to it.
set_target_properties(cpg PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
