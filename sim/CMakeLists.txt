# lightcap::sim: the studio simulator (scenario → features/images + ground truth). Depends on common/ only.
set(sim_sources)
if(sim_sources)
  lightcap_add_library(sim SOURCES ${sim_sources} PUBLIC_DEPS lightcap::common opencv_imgproc)
endif()
