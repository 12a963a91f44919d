# idl/: the DDS types, compiled by Cyclone's idlc into one static library.
# Only server/dds includes the generated headers.
idlc_generate(TARGET hv_idl_generated FILES hv_model.idl hv_service.idl DEFAULT_EXTENSIBILITY final)

# The generated C is compiled once here (idlc_generate's INTERFACE target
# would compile it into every consumer). No -Werror: it is not our code.
add_library(hv_idl STATIC)
target_link_libraries(hv_idl PRIVATE hv_idl_generated PUBLIC CycloneDDS::ddsc)
target_include_directories(hv_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
