# Assembled systems: schematics of library parts, each registering itself
# (systems/library.hpp), with their scenario files (scenarios/) and model
# files (models/); figures from roles, study add-ons.
add_library(fchps_systems library.cpp figures.cpp hybrid_parts.cpp addons.cpp fchps.cpp fc_supercap.cpp circuits.cpp
            battery_systems.cpp fuelcell_systems.cpp reference_systems.cpp)
fchps_library(fchps_systems systems)
target_link_libraries(fchps_systems PUBLIC fchps_components)
