// Every controller, one line each, in the order `waggle keys` lists them:
// WAGGLE_CONTROLLER(name) names `kController_name`, a ControllerEntry defined
// in robots/controllers/name.cc (see robots/controller.h). No include guard:
// the includer defines WAGGLE_CONTROLLER.
WAGGLE_CONTROLLER(crw)
WAGGLE_CONTROLLER(utility)
WAGGLE_CONTROLLER(rcs)
WAGGLE_CONTROLLER(silent)
WAGGLE_CONTROLLER(fordyca)
