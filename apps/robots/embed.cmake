# Writes a header with the bundled URDF files as raw string literals.
file(READ ${BAXTER} B)
file(READ ${MX} X)
file(WRITE ${OUT} "// Generated from fixtures/robots/ by apps/robots/embed.cmake. Do not edit.\n#pragma once\nnamespace mf::apps {\nconstexpr const char* kBaxterUrdf = R\"urdf(${B})urdf\";\nconstexpr const char* kManipulatorXUrdf = R\"urdf(${X})urdf\";\n}\n")
