#!/bin/sh
# clang with libFuzzer and the sanitizer runtimes for `make fuzz`: Debian's clang and, where the
# runtimes are packaged apart, libclang-rt-N-dev, installed by tests/system/apt_install.sh (root or
# password-less sudo; else it says what to run; waits for a held dpkg lock). Does nothing when
# clang++ already links a -fsanitize=fuzzer,address,undefined program.
#   --check: exit 0 when it does, 1 when not, installing nothing.
set -u
here=$(dirname "$0")

works() {
    command -v clang++ >/dev/null 2>&1 || return 1
    tmp=$(mktemp -d)
    printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' > "$tmp/t.cpp"
    clang++ -fsanitize=fuzzer,address,undefined "$tmp/t.cpp" -o "$tmp/t" >/dev/null 2>&1
    rc=$?
    rm -rf "$tmp"
    return $rc
}

works && exit 0
[ "${1:-}" = "--check" ] && exit 1
sh "$here/../system/apt_install.sh" "make fuzz (clang)" /usr/bin/clang++ clang || exit 1
works && { clang++ --version | head -n 1; exit 0; }
major=$(clang++ --version | sed -n 's/.*clang version \([0-9]*\).*/\1/p' | head -n 1)
runtime="$(clang++ -print-resource-dir)/lib/linux/libclang_rt.fuzzer-x86_64.a"
sh "$here/../system/apt_install.sh" "make fuzz (libFuzzer)" "$runtime" "libclang-rt-$major-dev" || exit 1
works || { echo "== make fuzz: clang++ cannot link -fsanitize=fuzzer,address,undefined" >&2; exit 1; }
clang++ --version | head -n 1
