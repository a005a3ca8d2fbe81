// The tubebed executable: all logic lives in the app library so that tests can drive it.
#include "app/cli.hpp"

int main(int argc, char** argv) {
    return tubebed::app::tubebedMain(argc, argv);
}
