#include <cstdio>
int main() { std::puts("couette: under construction"); return 0; }
