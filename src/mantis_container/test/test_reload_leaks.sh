#!/usr/bin/env bash
# Loading and unloading components 1,000 times leaks nothing.
#
#   test_reload_leaks.sh CYCLES_BINARY
#
# Each cycle loads a talker and a listener into a component manager, passes one image and
# unloads both (component_reload_cycles.cpp).
# 1. Valgrind: 1,000 cycles with a normal teardown; memcheck must report no definitely or
#    indirectly lost byte.
# 2. Growth (heaptrack): two runs that end with _exit() right after their last cycle, both
#    after 50 warm-up cycles, then 0 or 2,000 more. heaptrack reports every allocation still
#    live at _exit(); the difference between the runs is what 2,000 cycles left behind,
#    reachable or not. Each growing allocation is attributed to the innermost code that made
#    it: Mantis code must not grow (limit 16 kB of one-off noise; a leak of one pointer per
#    load would show as 32 kB).
#    The middleware's own growth is reported with its known upstream sites, not asserted:
#    - Cyclone DDS 0.10.2: ddsi_tkmap_find under endpoint creation -- the discovery writer
#      keeps a key-map entry per deleted endpoint until the participant is deleted
#      (cyclonedds#1487, fixed after 0.10.2); step 1 shows it is freed at exit.
#    - Fast DDS 2.9.1: EDP::update_{publication,subscription}_matched_status -- a matched
#      status per local endpoint GUID that is not erased when the endpoint is deleted.
set -euo pipefail
bin=$1
for tool in valgrind heaptrack heaptrack_print python3; do
  command -v $tool >/dev/null || {
    echo "$tool is not installed (Debian packages valgrind, heaptrack; launch_scripts/setup.sh installs them)" >&2
    exit 1
  }
done
work=$(mktemp -d /tmp/mantis_reload_leaks_XXXXXX)
trap 'rm -rf "$work"' EXIT
export ROS_LOCALHOST_ONLY=1
export ROS_DOMAIN_ID=$((120 + $$ % 80))
rmw=${MANTIS_RMW_IMPLEMENTATION:-cyclonedds}
cycles=1000
growth_cycles=2000   # twice the cycles: a per-cycle leak stands clear of one-off noise
warmup=50

echo "[$rmw] valgrind: $cycles load/unload cycles, then a normal teardown"
valgrind --leak-check=full --show-leak-kinds=definite,indirect --num-callers=24 \
  "$bin" --warmup 0 --cycles $cycles > "$work/valgrind.out" 2> "$work/valgrind.err" || {
  echo "the cycles under valgrind failed:" >&2; tail -n 40 "$work/valgrind.err" >&2; exit 1; }
summary=$(grep -E "definitely lost:|indirectly lost:|possibly lost:|still reachable:" "$work/valgrind.err" || true)
echo "$summary" | sed 's/^==[0-9]*==/  /'
for kind in definitely indirectly; do
  lost=$(echo "$summary" | sed -n "s/.*$kind lost: \([0-9,]*\) bytes.*/\1/p" | tr -d ,)
  if [[ -z $lost ]]; then
    if grep -q "All heap blocks were freed" "$work/valgrind.err"; then lost=0; else
      echo "FAIL: no leak summary from valgrind" >&2; tail -n 40 "$work/valgrind.err" >&2; exit 1; fi
  fi
  if (( lost != 0 )); then
    echo "FAIL: $lost bytes $kind lost after $cycles cycles:" >&2
    grep -B2 -A26 "are $kind lost" "$work/valgrind.err" | head -n 120 >&2
    exit 1
  fi
done

record() {  # NAME ARGS... -> path of the heaptrack data
  local name=$1; shift
  heaptrack -o "$work/$name" "$bin" "$@" > "$work/$name.out" 2> "$work/$name.err" || {
    echo "run '$name' failed:" >&2; cat "$work/$name.err" >&2; exit 1; }
  local file; file=$(ls "$work/$name".*zst "$work/$name".*gz 2>/dev/null | head -n1)
  [[ -n $file ]] || { echo "heaptrack wrote no data for '$name'" >&2; cat "$work/$name.err" >&2; exit 1; }
  echo "$file"
}
echo "[$rmw] heaptrack: $warmup warm-up cycles, then 0 or $growth_cycles more, ending in _exit()"
g0=$(record grow0 --warmup $warmup --cycles 0 --no-teardown)
g1=$(record grow1 --warmup $warmup --cycles $growth_cycles --no-teardown)
sed 's/^/  /' "$work/grow1.out"
heaptrack_print -f "$g1" -d "$g0" --flamegraph-cost-type leaked -F "$work/grow.stacks" > /dev/null

python3 - "$work/grow.stacks" "$growth_cycles" "$rmw" <<'PY'
import sys
grow_file, cycles, rmw = sys.argv[1], int(sys.argv[2]), sys.argv[3]
KNOWN = {   # middleware sites that grow per created-and-deleted endpoint (see above)
    'ddsi_tkmap_find': 'Cyclone DDS 0.10.2 key map per deleted endpoint (cyclonedds#1487)',
    'EDP::update_publication_matched_status': 'Fast DDS 2.9.1 matched-status map per writer',
    'EDP::update_subscription_matched_status': 'Fast DDS 2.9.1 matched-status map per reader',
}
ALLOCATORS = ('malloc', 'calloc', 'realloc', 'operator new', 'ddsrt_malloc', 'ddsrt_calloc',
              'ddsrt_realloc', 'dds_alloc', 'ddsrt_strdup', 'std::', '__gnu_cxx', '__')

def owner(frames):
    """'mantis' when Mantis code made the allocation, else 'middleware'."""
    for frame in reversed(frames):          # innermost first
        name = frame.strip()
        if name.startswith(ALLOCATORS):
            continue
        return 'mantis' if name.startswith(('mantis', '(anonymous namespace)::cycle', 'main')) \
            else 'middleware'
    return 'middleware'

stacks = []
for line in open(grow_file):
    stack, _, value = line.rstrip('\n').rpartition(' ')
    frames = [f for f in stack.split(';') if f.strip()]
    if frames:
        stacks.append((frames, int(value)))

def show(entries, limit=6):
    for frames, value in sorted(entries, key=lambda s: -abs(s[1]))[:limit]:
        print(f'    {value:+d} B  ' + ' <- '.join(f[:90] for f in reversed(frames[-10:])))

ours = [(f, v) for f, v in stacks if owner(f) == 'mantis']
theirs = [(f, v) for f, v in stacks if owner(f) != 'mantis']
known = {k: sum(v for f, v in theirs if any(k in x for x in f)) for k in KNOWN}
rest = sum(v for f, v in theirs if not any(k in x for k in KNOWN for x in f))
ours_total = sum(v for _, v in ours)
print(f'[{rmw}] growth over {cycles} load/unload cycles of a talker and a listener:')
print(f'  allocated by Mantis code: {ours_total:+d} B ({ours_total / cycles:+.2f} B/cycle)')
for k, text in KNOWN.items():
    if known[k]:
        print(f'  middleware, {text}: {known[k]:+d} B ({known[k] / cycles:+.1f} B/cycle)')
print(f'  middleware, elsewhere (caches, free lists, history buffers): {rest:+d} B')
# One-off noise: a middleware thread may still hold one component's objects at _exit(), a hash
# table may have grown its bucket array once (together up to ~8 kB seen). A leak of one pointer
# per load adds 2 x 8 B x 2000 = 32 kB.
LIMIT = 16384
if abs(ours_total) > LIMIT:
    print(f'FAIL: Mantis allocations grew by {ours_total:+d} B over {cycles} cycles '
          f'(limit {LIMIT} B); largest sites:')
    show(ours)
    sys.exit(1)
PY
