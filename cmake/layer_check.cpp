// The program of a layer check (calibration/CMakeLists.txt): it does nothing; its link, with one
// layer's library linked whole and only the layers that layer may use, is the check.
int main() {
  return 0;
}
