#!/usr/bin/env python3
"""Give a fresh clone back the file times of the last CI run, file by file,
where the content is the same, so that cargo's cache outside the clone
(.ci/run: HIL_CI_CACHE) sees unchanged files as unchanged.

Cargo decides what to rebuild by file times: a source newer than what was
built from it is rebuilt. A fresh clone gives every file the time of the
clone, so without this every workspace crate would be rebuilt although
nothing changed. A file's time is restored only when its git blob (its
content) is the one recorded with that time; any other file keeps the
clone's time, newer than every cached build, and what depends on it is
rebuilt. So the cache can make a build faster, never stale.

  mtimes.py restore FILE   set the recorded times of unchanged files
  mtimes.py record FILE    record every tracked file's blob and time
"""
import os
import subprocess
import sys


def tracked():
    """(path, blob) of every file git tracks in this checkout."""
    out = subprocess.run(
        ["git", "ls-files", "-s", "-z"], check=True, capture_output=True
    ).stdout
    for entry in out.split(b"\0"):
        if not entry:
            continue
        meta, path = entry.split(b"\t", 1)
        mode, blob, _stage = meta.split(b" ")
        if mode.startswith(b"120"):  # a symbolic link: its own time does not matter
            continue
        yield os.fsdecode(path), blob.decode()


def record(file):
    rows = []
    for path, blob in tracked():
        try:
            ns = os.stat(path).st_mtime_ns
        except FileNotFoundError:
            continue
        rows.append(f"{blob}\t{ns}\t{path}\n")
    tmp = file + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.writelines(rows)
    os.replace(tmp, file)
    print(f"mtimes: recorded {len(rows)} files in {file}")


def restore(file):
    if not os.path.exists(file):
        print(f"mtimes: no record at {file} (a cold cache): nothing restored")
        return
    dirty = subprocess.run(
        ["git", "status", "--porcelain", "--untracked-files=no"],
        check=True, capture_output=True,
    ).stdout
    if dirty:
        # A changed working file may still carry its index blob's name.
        print("mtimes: the checkout has uncommitted changes: nothing restored")
        return
    known = {}
    with open(file, encoding="utf-8") as f:
        for line in f:
            blob, ns, path = line.rstrip("\n").split("\t", 2)
            known[path] = (blob, int(ns))
    same = changed = 0
    for path, blob in tracked():
        rec = known.get(path)
        if rec is not None and rec[0] == blob:
            os.utime(path, ns=(rec[1], rec[1]))
            same += 1
        else:
            changed += 1
    print(f"mtimes: {same} unchanged files given their recorded time, {changed} new or changed")


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("record", "restore"):
        sys.exit(__doc__)
    {"record": record, "restore": restore}[sys.argv[1]](sys.argv[2])


if __name__ == "__main__":
    main()
