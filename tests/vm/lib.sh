# shellcheck shell=bash
# lib.sh: helpers shared by prepare.sh and run-in-vm.sh (sourced, bash).

# elf_is_static FILE: true if FILE is an ELF without a PT_INTERP header,
# i.e. it needs no dynamic loader and can run in the busybox guest.
elf_is_static() {
    local f=$1 phoff phentsize phnum i
    [ "$(head -c 4 "$f" 2>/dev/null | od -An -c | tr -d ' ')" = '177ELF' ] || return 1
    phoff=$(elf_u "$f" 32 8)
    phentsize=$(elf_u "$f" 54 2)
    phnum=$(elf_u "$f" 56 2)
    for ((i = 0; i < phnum; i++)); do
        [ "$(elf_u "$f" $((phoff + i * phentsize)) 4)" = 3 ] && return 1
    done
    return 0
}

# elf_u FILE OFFSET BYTES: little-endian unsigned integer at OFFSET.
elf_u() { od -An -t "u$3" -j "$2" -N "$3" "$1" | tr -d ' '; }

# elapsed START: seconds since START (a `date +%s.%N` value), 2 decimals.
elapsed() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }'; }
