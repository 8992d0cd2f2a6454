#!/bin/sh
# Install Debian packages that `make test` / `make fuzz` need, with manners:
#   apt_install.sh WHAT CHECK_PATH PACKAGE...
# Does nothing when CHECK_PATH exists. As root (or with password-less sudo) it installs the
# packages, waiting up to 5 minutes for another apt/dpkg to release its lock. Otherwise it never
# prompts: it says what is missing and the command to run, and exits 3 so the caller can decide
# whether that is fatal (the browser tests, for one, are then skipped).
set -u
what=$1; check=$2; shift 2
[ -e "$check" ] && exit 0
if [ "$(id -u)" -eq 0 ]; then
    SUDO=
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    SUDO="sudo -n"
else
    echo "== $what: $check is missing and installing it needs root; run" >&2
    echo "==     sudo apt-get install $*" >&2
    echo "== and start again (until then what needs it is skipped)" >&2
    exit 3
fi
export DEBIAN_FRONTEND=noninteractive
echo "== $what: installing $* (Debian packages, apt-get)"
log=$(mktemp)
tries=0
until { $SUDO apt-get -qq -o DPkg::Lock::Timeout=60 update && \
        $SUDO apt-get install -y -qq -o DPkg::Lock::Timeout=60 "$@" >/dev/null; } 2>"$log"; do
    cat "$log" >&2
    tries=$((tries + 1))
    # only a held lock is worth waiting for; anything else (no such package, no network) is final
    if ! grep -qi 'lock' "$log" || [ $tries -ge 5 ]; then
        echo "== $what: apt-get failed; run 'sudo apt-get install $*' by hand" >&2
        rm -f "$log"
        exit 3
    fi
    echo "== $what: another package manager holds the apt/dpkg lock, retrying in 60 s ($tries/5)" >&2
    sleep 60
done
rm -f "$log"
[ -e "$check" ]
