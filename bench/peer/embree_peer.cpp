// TEMPORARY placeholder: the Embree peer lands with the CLI change.
#include "peer/embree_peer.hpp"
