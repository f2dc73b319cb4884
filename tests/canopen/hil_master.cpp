#include <cstdio>
int main() {
  std::fputs("canopen_hil_master: not implemented yet\n", stderr);
  return 1;
}
