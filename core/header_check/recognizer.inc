// Header check of recognizer.hpp (see CMakeLists.txt here).
#define MF_CHECK_PRESET(Cfg, Tag) template class mf::Recognizer<Cfg>;
