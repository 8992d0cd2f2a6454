#!/bin/sh
# clang with libFuzzer and the sanitizer runtimes for `make fuzz` (Debian's packages: clang and,
# where the runtimes are packaged apart, libclang-rt-N-dev). Idempotent: does nothing when clang++
# already links a -fsanitize=fuzzer,address,undefined program. Not root: prints what to run.
# --check: exit 0 when clang works, 1 when not, installing nothing.
set -e
CXX=${FUZZ_CXX:-clang++}

works() {
    command -v "$CXX" >/dev/null 2>&1 || return 1
    tmp=$(mktemp -d)
    printf 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }\n' > "$tmp/t.cpp"
    if "$CXX" -fsanitize=fuzzer,address,undefined "$tmp/t.cpp" -o "$tmp/t" >/dev/null 2>&1; then
        rm -rf "$tmp"; return 0
    fi
    rm -rf "$tmp"; return 1
}

if works; then
    exit 0
fi
if [ "$1" = "--check" ]; then
    exit 1
fi
if [ "$(id -u)" -ne 0 ]; then
    echo "make fuzz needs clang with libFuzzer; as root run:" >&2
    echo "  apt-get update && apt-get install -y clang && apt-get install -y libclang-rt-\$(clang --version | sed -n 's/.*clang version \([0-9]*\).*/\1/p')-dev" >&2
    exit 1
fi
export DEBIAN_FRONTEND=noninteractive

# apt-get, retried while another dpkg/apt holds the lock (up to about 5 minutes)
apt_retry() {
    i=0
    until apt-get -o DPkg::Lock::Timeout=30 "$@"; do
        i=$((i + 1))
        if [ "$i" -ge 10 ]; then
            echo "apt-get $*: failed (dpkg lock held too long or the package is missing)" >&2
            return 1
        fi
        echo "apt-get busy (dpkg lock?), retrying in 10 s ($i/10)" >&2
        sleep 10
    done
}

echo "== installing clang and libFuzzer (Debian packages; first time about a minute)"
apt_retry update -qq
apt_retry install -y -qq clang >/dev/null
major=$(clang --version | sed -n 's/.*clang version \([0-9]*\).*/\1/p' | head -n 1)
if apt-cache show "libclang-rt-$major-dev" >/dev/null 2>&1; then
    apt_retry install -y -qq "libclang-rt-$major-dev" >/dev/null
fi
if ! works; then
    echo "clang is installed but cannot link -fsanitize=fuzzer,address,undefined" >&2
    exit 1
fi
"$CXX" --version | head -n 1
