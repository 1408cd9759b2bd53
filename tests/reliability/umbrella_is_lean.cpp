// Compiled (not run) by the test packaging.umbrella_is_lean, with only -I include,
// Eigen and fmt: the core header must compile alone and pull in no file I/O.
// Each #error below is what the test reports when qrecover/qrecover.hpp includes io/ again.
#include <qrecover/qrecover.hpp>

#if defined(O_RDONLY) || defined(O_CREAT)
#error "qrecover/qrecover.hpp pulls in <fcntl.h>: file I/O belongs in qrecover/io.hpp"
#endif
#if defined(R_OK) || defined(_UNISTD_H)
#error "qrecover/qrecover.hpp pulls in <unistd.h>: file I/O belongs in qrecover/io.hpp"
#endif
#if defined(_GLIBCXX_FILESYSTEM)
#error "qrecover/qrecover.hpp pulls in <filesystem>: file I/O belongs in qrecover/io.hpp"
#endif

static_assert(qrecover::version_major >= 0, "the checked-in version header is found");

int main() { return qrecover::QTable<2, 3>().states() == 2 ? 0 : 1; }
