# hwm_watermark: everything GL-free (mesh, I/O, wavelet, keys, schemes, attacks, metrics, evaluation).
add_library(hwm_watermark STATIC
  core/mesh.cpp
  core/topology.cpp
  core/mesh_stats.cpp
  core/mesh_diagnosis.cpp
  io/atomic_file.cpp
  io/mesh_io.cpp
  io/openmesh_bridge.cpp
  wavelet/lazy_wavelet.cpp
  wavelet/partial_analysis.cpp
  wavelet/hat_fit.cpp
  attacks/subdivision.cpp
  attacks/attacks.cpp
  attacks/noise.cpp
  attacks/smoothing.cpp
  attacks/quantization.cpp
  attacks/local.cpp
  attacks/connectivity.cpp
  metrics/closest_point.cpp
  metrics/hausdorff.cpp
  metrics/msdm.cpp
  eval/evaluation.cpp
  remesh/maps.cpp
  remesh/remesher.cpp
  keys/keys.cpp
  schemes/payload.cpp
  schemes/edge_order.cpp
  schemes/robust.cpp
  schemes/robust_coding.cpp
  schemes/robust_primitive.cpp
  schemes/high_capacity.cpp
  schemes/fragile.cpp
  schemes/hierarchical.cpp
  informed/informed.cpp
  informed/registration.cpp
)
target_include_directories(hwm_watermark PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hwm_watermark
  PUBLIC Threads::Threads
  PRIVATE Open3D::Open3D OpenMeshCore OpenMeshTools TBB::tbb fec PkgConfig::SODIUM PkgConfig::GMP ZLIB::ZLIB)
