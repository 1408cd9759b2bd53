// LD_PRELOAD seam for cli_hostile2.sh case 2: makes the attack of issue 23 item 2 (`ln -s decoy
// F.sym && mv -T F.sym F`) at the last instant of a save, deterministically. When a rename
// (rename, renameat, renameat2) is about to put a file at a name whose last component is
// $QRECOVER_SWAP_NAME, that name is first swapped for a symbolic link to $QRECOVER_SWAP_TO,
// once, then the rename goes on as asked.
#include <dlfcn.h>
#include <fcntl.h>
#include <stdio.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace {

bool swapped = false;

void swap_if_named(int dir_fd, const char* to) {
  const char* name = std::getenv("QRECOVER_SWAP_NAME");
  const char* link_to = std::getenv("QRECOVER_SWAP_TO");
  const char* slash = std::strrchr(to, '/');
  const char* last = slash != nullptr ? slash + 1 : to;
  if (swapped || name == nullptr || link_to == nullptr || std::strcmp(last, name) != 0) {
    return;
  }
  swapped = true;
  const std::string staged = std::string(to) + ".sym";
  if (::symlinkat(link_to, dir_fd, staged.c_str()) == 0) {
    // The raw system call: the interposed functions below must not see this rename.
    (void)::syscall(SYS_renameat2, dir_fd, staged.c_str(), dir_fd, to, 0U);
  }
}

template <class F>
F next(const char* symbol) {
  return reinterpret_cast<F>(::dlsym(RTLD_NEXT, symbol));
}

}  // namespace

extern "C" {

int rename(const char* from, const char* to) {
  swap_if_named(AT_FDCWD, to);
  return next<int (*)(const char*, const char*)>("rename")(from, to);
}

int renameat(int from_dir, const char* from, int to_dir, const char* to) {
  swap_if_named(to_dir, to);
  return next<int (*)(int, const char*, int, const char*)>("renameat")(from_dir, from, to_dir, to);
}

int renameat2(int from_dir, const char* from, int to_dir, const char* to, unsigned flags) {
  swap_if_named(to_dir, to);
  return next<int (*)(int, const char*, int, const char*, unsigned)>("renameat2")(
      from_dir, from, to_dir, to, flags);
}
}
