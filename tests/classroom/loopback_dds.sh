# Sourced by the classroom and image-generator test scripts: Cyclone DDS on the loopback interface
# only, and a DDS domain of the script's own, so tests running at once (and other runs of one test)
# never see each other's cabs. The ranges: 20-99 cli.classroom_cabs, 100-159 cli.classroom_station,
# 160-219 its browser test (station_browser.mjs picks its own there), 220-232 the IG tests.
export CYCLONEDDS_URI='<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/></Interfaces></General></Domain></CycloneDDS>'
own_domain() {  # own_domain FIRST COUNT: a domain in FIRST .. FIRST + COUNT - 1, by this process's id
  echo $(( $1 + $$ % $2 ))
}
