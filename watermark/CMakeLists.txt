# hwm_watermark: everything GL-free (mesh, I/O, wavelet, keys, schemes, attacks, metrics, evaluation).
add_library(hwm_watermark STATIC
  core/mesh.cpp
  core/digits.cpp
  core/laplacian.cpp
  core/topology.cpp
  core/components.cpp
  core/mesh_stats.cpp
  wavelet/level_stats.cpp
  core/mesh_diagnosis.cpp
  io/atomic_file.cpp
  io/mesh_io.cpp
  io/read_off.cpp
  io/read_obj.cpp
  io/read_ply.cpp
  io/read_stl.cpp
  io/mesh_asset.cpp
  io/weld.cpp
  io/gltf_io.cpp
  io/gltf_accessors.cpp
  io/gltf_patch.cpp
  io/gltf_write.cpp
  io/gltf_look.cpp
  core/openmesh_bridge.cpp
  wavelet/lazy_wavelet.cpp
  wavelet/hierarchy.cpp
  wavelet/semiregular_parts.cpp
  wavelet/partial_analysis.cpp
  wavelet/hat_fit.cpp
  attacks/subdivision.cpp
  attacks/attacks.cpp
  attacks/noise.cpp
  attacks/quantization.cpp
  attacks/local.cpp
  attacks/connectivity.cpp
  metrics/closest_point.cpp
  metrics/hausdorff.cpp
  metrics/msdm.cpp
  eval/evaluation.cpp
  remesh/maps.cpp
  remesh/remesher.cpp
  remesh/surface_mover.cpp
  remesh/surface_repair.cpp
  remesh/transfer.cpp
  remesh/stress_shapes.cpp
  keys/keys.cpp
  schemes/payload.cpp
  schemes/edge_order.cpp
  schemes/robust.cpp
  schemes/robust_extract.cpp
  schemes/robust_informed.cpp
  schemes/robust_coding.cpp
  schemes/robust_primitive.cpp
  schemes/hc_coded.cpp
  schemes/hc_model.cpp
  schemes/high_capacity.cpp
  schemes/fragile.cpp
  schemes/fragile_geometry.cpp
  schemes/fragile_steps.cpp
  schemes/fragile_marker.cpp
  schemes/hierarchical.cpp
  schemes/embed.cpp
  schemes/parameters.cpp
  informed/informed.cpp
  informed/registration_loader.cpp
)
target_include_directories(hwm_watermark PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The test build's AddressSanitizer makes the remesher, its stress shapes, OpenMesh's decimater (templates
# instantiated in these files) and the closest-point searches several times slower, and the remesher's tests
# sweep 15 meshes at J = 4: these files keep UndefinedBehaviorSanitizer and leave out AddressSanitizer (the
# fuzz build, ./scripts/fuzz, keeps it on the metrics that the fuzz targets reach).
if(HWM_SANITIZE)
  set_source_files_properties(remesh/maps.cpp remesh/remesher.cpp remesh/surface_mover.cpp remesh/surface_repair.cpp
    remesh/stress_shapes.cpp attacks/connectivity.cpp
    metrics/closest_point.cpp metrics/hausdorff.cpp
    PROPERTIES COMPILE_OPTIONS "-fno-sanitize=address")
endif()
# stb_image: decoding a glTF's base-colour texture for the viewer's texture map (io/gltf_io.cpp).
pkg_check_modules(STB_IMAGE REQUIRED IMPORTED_TARGET stb)
target_link_libraries(hwm_watermark
  PUBLIC Threads::Threads
  PRIVATE ${CMAKE_DL_LIBS} TinyGLTF::TinyGLTF draco::draco PkgConfig::STB_IMAGE Eigen3::Eigen OpenMeshCore OpenMeshTools TBB::tbb fec PkgConfig::SODIUM PkgConfig::GMP ZLIB::ZLIB)

# libhwm_registration.so: the Open3D code of the informed extraction, loaded at run time by
# informed/registration_loader.cpp (informed/registration_module.h), so that no other command pays for
# loading Open3D. It carries its own copy of the two core files it calls.
if(NOT HWM_FUZZ)  # the fuzz targets never reach the registration
  set(HWM_MODULE_DIR ${CMAKE_BINARY_DIR}/lib)
  add_library(hwm_registration MODULE informed/registration.cpp informed/registration_entry.cpp
    informed/surface_geometry.cpp core/mesh.cpp core/topology.cpp)
  target_include_directories(hwm_registration PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # OpenMP: the RANSAC runs on one OpenMP thread (registration.cpp), for which the module sets the thread count.
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(hwm_registration PRIVATE Open3D::Open3D embree OpenMP::OpenMP_CXX)
  set_target_properties(hwm_registration PROPERTIES PREFIX "lib" LIBRARY_OUTPUT_DIRECTORY ${HWM_MODULE_DIR}
                        CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  target_compile_definitions(hwm_watermark PRIVATE HWM_MODULE_DIR="${HWM_MODULE_DIR}")
  add_dependencies(hwm_watermark hwm_registration)
endif()
