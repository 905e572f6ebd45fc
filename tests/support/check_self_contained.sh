#!/bin/sh
# The repository stands on its own: no text file in it may cite notes or issue numbers that a
# reader of the repository does not have. It fails on
#   - paths into the private notes folder: "../shared", "/work/shared";
#   - the private notes by name: pvn3d-spec.md, bop-peers-data.md, ncnn-lavapipe.md,
#     vulkan-runtimes.md, DESIGN.md (none of them is in the tree);
#   - their section numbers cited as "spec 1.5", "spec section 4", "spec sections 2.3";
#   - issue numbers: "issue 8", "Issue 6(c)", "issues 3", "issue #104".
# Allowed: an issue of another project written as its URL, github.com/<owner>/<repo>/issues/<N>
# (the "/" before the number keeps it out of the pattern). Cite the paper, the official code
# (github.com/ethnhe/PVN3D), the BOP toolkit or docs/ (pvn3d-notes.md, bop-notes.md) instead.
#
# Usage: check_self_contained.sh REPO_ROOT     checks the tracked and untracked, not ignored, text
#                                              files of the work tree (binary files are skipped)
#        check_self_contained.sh --self-test   proves on a scratch repository that every pattern
#                                              is caught and the URL form is not
# This file is the one place the patterns may appear, so it is left out of the check.
set -u

self=tests/support/check_self_contained.sh
pattern='\.\./shared|/work/shared'
pattern="$pattern"'|pvn3d-spec|bop-peers-data|ncnn-lavapipe|vulkan-runtimes|DESIGN\.md'
pattern="$pattern"'|(^|[^a-z_])spec (sections? )?[0-9]|issues? #?[0-9]'

check() {
  root=$1
  if ! command -v git >/dev/null 2>&1; then
    echo "check_self_contained: git is not installed (scripts/setup.sh installs it)"
    return 2
  fi
  if ! why=$(git -C "$root" rev-parse --is-inside-work-tree 2>&1); then
    echo "check_self_contained: $root: git cannot read it as a work tree (the check reads git's"
    echo "file list): $why"
    return 2
  fi
  files=$(git -C "$root" ls-files --cached --others --exclude-standard | grep -c -v -x "$self")
  hits=$(git -C "$root" grep --untracked -I -n -i -E "$pattern" -- . ":(exclude)$self")
  status=$?
  if [ "$status" -gt 1 ]; then
    echo "check_self_contained: git grep failed (status $status)"
    return 2
  fi
  if [ -n "$hits" ]; then
    printf '%s\n' "$hits"
    echo "check_self_contained: FAILED: $(printf '%s\n' "$hits" | wc -l) line(s) cite private notes or"
    echo "issue numbers; cite the paper, the official code, the BOP toolkit or docs/ instead"
    return 1
  fi
  echo "check_self_contained: PASSED: $files files, no citation of private notes or issue numbers"
  return 0
}

self_test() {
  scratch=$(mktemp -d) || return 2
  trap 'rm -rf "$scratch"' EXIT
  git -C "$scratch" init -q || return 2
  mkdir -p "$scratch/tests/support" "$scratch/docs"
  cp "$0" "$scratch/$self"
  cat >"$scratch/docs/bad.md" <<'BAD'
see ../shared/reference/x.md
see /work/shared/DESIGN.md
as DESIGN.md says
pvn3d-spec.md section 5
bop-peers-data.md section 1
(spec 1.5)
(spec section 4)
spec sections 2.3 and 2.4
Issue 6(c): two copies
(issue 8)
PVN3D issue #104
BAD
  cat >"$scratch/docs/good.md" <<'GOOD'
github.com/ethnhe/PVN3D/issues/104
docs/pvn3d-notes.md section 5
the Vulkan specification, VkSpecializationInfo spec 
an issue of precision
GOOD
  printf 'binary\000issue 1\n' >"$scratch/docs/blob.bin"
  git -C "$scratch" add -A
  out=$(check "$scratch")
  status=$?
  want=$(grep -c '' "$scratch/docs/bad.md")
  got=$(printf '%s\n' "$out" | grep -c '^docs/bad.md:')
  others=$(printf '%s\n' "$out" | grep -c -v -e '^docs/bad.md:' -e '^check_self_contained: FAILED' \
    -e '^issue numbers; cite')
  if [ "$status" -ne 1 ] || [ "$got" -ne "$want" ] || [ "$others" -ne 0 ]; then
    printf '%s\n' "$out"
    echo "check_self_contained: self-test FAILED: expected exactly the $want lines of docs/bad.md"
    echo "(status 1), got $got of them and $others other lines (status $status)"
    return 1
  fi
  rm "$scratch/docs/bad.md"
  if ! out=$(check "$scratch"); then
    printf '%s\n' "$out"
    echo "check_self_contained: self-test FAILED: the allowed forms were reported"
    return 1
  fi
  echo "check_self_contained: self-test PASSED: $want bad lines caught, URL form and binary allowed"
}

case "${1:-}" in
  --self-test) self_test ;;
  "") echo "usage: check_self_contained.sh REPO_ROOT | --self-test"; exit 2 ;;
  *) check "$1" ;;
esac
