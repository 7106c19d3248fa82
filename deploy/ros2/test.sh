#!/usr/bin/env bash
# The ROS 2 interop tests of `asgism ros2 control` against an independent DDS (Eclipse
# Cyclone DDS, PyPI `cyclonedds`), over loopback only:
#
#   bash deploy/ros2/test.sh
#
# 1. python/setup.sh (the .venv with the asgism package; installs only what is
#    missing), then cyclonedds from deploy/ros2/requirements.txt if the venv lacks it;
#    the `asgism` binary (release, quick when up to date);
# 2. discovery on loopback with no multicast: Cyclone on 127.0.0.1 with unicast peers
#    (CYCLONEDDS_URI below); RustDDS announces itself to the same-host peers on
#    127.0.0.1 by default. A DDS domain of its own (ROS_DOMAIN_ID, else one drawn
#    from the process id) keeps other runs apart;
# 3. deploy/ros2/robot.py lockstep: 30 s of the paper scene (asg-ism-safe) in
#    lock-step, the trajectory equal to `asgism run`'s to 1e-9 m, reached, 0 collisions;
# 4. deploy/ros2/robot.py faults: stale and malformed measurements give zero effort,
#    a status and a log line; a goal inside an obstacle is rejected on the status.
#
# Each run is bounded (`timeout`); the robot stops the controller it started. Prints
# "N passed, N failed" and exits 1 when a test failed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
bash python/setup.sh
py="$root/.venv/bin/python"
if ! "$py" -c "import cyclonedds" >/dev/null 2>&1; then
    echo "ros2 test: installing $(grep -v '^#' deploy/ros2/requirements.txt | tr '\n' ' ')"
    "$py" -m pip install --disable-pip-version-check --quiet -r deploy/ros2/requirements.txt
fi
cargo build --release --quiet --bin asgism
domain="${ROS_DOMAIN_ID:-$(( 100 + $$ % 100 ))}"
export CYCLONEDDS_URI='<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
echo "ros2 test: DDS domain $domain, Cyclone on loopback with unicast peers"
passed=0
failed=0
for mode in lockstep faults; do
    echo "== ros2 interop: $mode"
    if timeout 600 "$py" deploy/ros2/robot.py "$mode" --asgism target/release/asgism \
        --domain "$domain" --timeout 500; then
        passed=$((passed + 1))
    else
        failed=$((failed + 1))
    fi
done
echo "ros2: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
