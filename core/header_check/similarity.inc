// Header check of similarity.hpp (see CMakeLists.txt here).
#define MF_CHECK_SCALAR(T)                                                                       \
  [[maybe_unused]] static const auto mf_check_dcos_##T = &mf::dcos<T, 3>;                        \
  [[maybe_unused]] static const auto mf_check_flow_term_##T = &mf::flow_term<T, 3>;              \
  [[maybe_unused]] static const auto mf_check_flow_similarity_##T = &mf::flow_similarity<T, 3>;  \
  [[maybe_unused]] static const auto mf_check_flow_descriptor_##T = &mf::flow_descriptor<T>;
