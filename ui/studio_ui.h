// The studio's panels (Dear ImGui 1.86) over a StudioController: Prompt, Species (list and
// Invent), Viewport, Timeline, History, Export, and the keyboard shortcuts. Backend-agnostic: a
// host (the GLFW window of app/, or ui/headless_host.h for tests and --headless) feeds ImGui its
// input, calls frame() between ImGui::NewFrame() and ImGui::Render(), then draw() to put the
// viewport and the UI into the bound framebuffer.
//
// Keys: the hosts fill io.KeysDown[] with GLFW key codes and io.KeyMap as ImGui's GLFW backend
// does (ImGui 1.86 has no io.AddKeyEvent; ui/key_codes.h names the codes used here).
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "render/gl_api.h"
#include "render/orbit_camera.h"
#include "render/progressive_view.h"
#include "render/render_target.h"
#include "render/skeleton_renderer.h"
#include "render/skeleton_scene.h"
#include "ui/panel_layout.h"
#include "ui/studio_controller.h"

struct ImVec2;

namespace xmogen::ui {

struct UiRect {
  float x = 0, y = 0, w = 0, h = 0;  // ImGui display coordinates (top-left origin)
  bool contains(float px, float py) const { return px >= x && py >= y && px < x + w && py < y + h; }
};

class StudioUi {
 public:
  explicit StudioUi(StudioController& controller);
  ~StudioUi();

  // Builds every panel for this frame and handles the shortcuts; advances the controller by
  // io.DeltaTime.
  void frame();
  // After ImGui::Render(): the viewport (figure, floor, ...) into its rectangle of the bound
  // framebuffer, then ImGui's draw data over it. `renderer` must belong to the current context;
  // `framebuffer_scale` is pixels per ImGui unit (1 headless).
  void draw(render::SkeletonRenderer& renderer, int framebuffer_width, int framebuffer_height,
            float framebuffer_scale = 1);

  StudioController& controller() { return controller_; }
  // The window asks to close: true when quitting loses nothing (no unsaved changes, or they
  // are in the autosave now). Otherwise false, and the "Quit without your changes?" prompt
  // opens; the host keeps the window and asks again once quitConfirmed() (the prompt's "Quit
  // without them") or on the next close.
  bool confirmQuit();
  bool quitConfirmed() const { return quit_confirmed_; }
  bool quitPromptOpen() const { return quit_prompt_; }
  // The prompt panel's fields (tests and scripts set them as a user would by typing).
  GenerateRequest& request() { return request_; }
  std::string& inventName() { return invent_name_; }
  // Invent's "Use for generation": the preview's species and its bones as shown (after Reroll
  // and the sliders) into the request. Picking a species in the list clears the bones.
  void useSpeciesPreview();
  // The Prompt panel's "Use the take's skeleton": the selected take's species and the bones it
  // was made on (measured from its motion) into the request, e.g. a reopened project's take made
  // on Invent's bones. False (nothing changed) when no take is selected or it names no species.
  bool useTakeSkeleton();
  // Invent's bones file field (Save bones / Load bones).
  std::string& bonesPath() { return bones_path_; }
  // The panels' fields to and from the controller's draft (StudioController::draft): frame()
  // shows a draft that open() or recover() brought, first thing, and reports the fields last.
  // Scripts call it after `open`, before they set fields of their own.
  void showDraftOfDocument();
  // The fields into the controller's draft, as frame() does last. Scripts call it after every
  // command (and once before the first: the fields as shown), so a `save` right after `prompt`
  // writes the prompt, and a field typed by a script is an unsaved change.
  void reportFieldsToDraft();
  render::OrbitCamera& camera() { return camera_; }
  const UiRect& viewportRect() const { return viewport_; }
  const UiRect& timelineTracksRect() const { return tracks_; }
  // Where frame f of the timeline is, in display x (for tests that drag on it).
  float timelineX(double frame) const;
  // The take whose pose the viewport shows (0: the Invent preview or nothing).
  int shownTake() const { return shown_take_; }
  int transitionPartner() const { return second_take_; }  // Ctrl+click on a second take
  // The autosave the recovery prompt offers (nullopt when none, or once answered).
  const std::optional<std::filesystem::path>& recoveryOffer() const { return recovery_offer_; }
  void answerRecovery(bool recover);
  // Where the recovery prompt's Recover button was last drawn (tests click it).
  const UiRect& recoverButtonRect() const { return recover_button_; }
  const char* exportFormat() const;
  // How often the 3-D view was drawn (it is redrawn only when what it shows changes).
  uint64_t viewRedraws() const { return view_redraws_; }
  std::string exportPath() const { return export_path_; }

 private:
  void layout();
  void beginPanel(const char* name, const PanelRect& rect, int extra_flags = 0);
  void promptPanel();
  void speciesPanel();
  void speciesList();  // the Species panel's tabs
  void inventTab();
  void bonesFileControls();
  void viewportPanel();
  // The colour behind every panel (they draw no background of their own).
  static std::array<float, 3> panelBackground();
  void timelinePanel();
  void historyPanel();
  void exportPanel();
  void statusBar();
  void shortcuts();
  void frameCameraOnShown();
  const render::ClipScene* sceneOfShown();

  StudioController& controller_;
  GenerateRequest request_;
  std::string species_filter_, invent_name_ = "okapi", regen_prompt_, transition_prompt_;
  uint64_t invent_seed_ = 0;
  double invent_temperature_ = 0;
  std::array<float, 5> invent_scales_{1, 1, 1, 1, 1};  // the Invent sliders, per bone group
  std::string bones_path_ = "out/skeleton.bones.json";
  std::string bones_source_;         // what request_.bones came from, for the Prompt panel
  std::string tab_preview_species_;  // the preview's species the Species panel's tabs last saw
  uint64_t shown_draft_epoch_ = 0;   // the controller's draftEpoch() the fields show
  ProjectDraft fieldsAsDraft() const;
  int bridge_frames_ = 20;
  int export_format_ = 0, export_fps_ = 2;  // indices into the panels' lists
  bool export_selection_only_ = false, show_seconds_ = false;
  bool export_bone_mesh_ = true;  // .glb: the skinned bone mesh beside the armature
  std::string export_path_ = "out/take.glb";
  std::string project_path_field_;
  // Crash recovery: asked at the first frame, and after each open, when an autosave is newer than
  // the project.
  bool recovery_checked_ = false;
  uint64_t recovery_checked_for_ = 0;  // the document it was asked for (documentEpoch)
  std::optional<std::filesystem::path> recovery_offer_;
  std::string replace_target_;  // the file the "Replace the file?" prompt is about
  std::string rename_field_;    // the History panel's "Rename take" field
  bool quit_prompt_ = false, quit_confirmed_ = false;
  void quitPrompt();
  void recoveryPrompt();
  render::OrbitCamera camera_;
  bool camera_framed_ = false;
  render::SceneStyle style_;
  PanelLayout layout_;
  UiRect viewport_, tracks_, ruler_, recover_button_;
  int shown_take_ = 0, second_take_ = 0, framed_take_ = -1;
  // Viewport scene cache: rebuilt when the shown take (or its motion) changes.
  std::unique_ptr<render::ClipScene> scene_;
  const MotionClip* scene_motion_ = nullptr;
  std::shared_ptr<const MotionClip> live_clip_;  // the live preview being shown
  BoneLengths preview_bones_{};
  BodyPlan preview_plan_ = BodyPlan::kBiped;
  uint64_t scene_serial_ = 1;  // bumped whenever scene_ is rebuilt
  // The 3-D view's own framebuffer and what it last drew (StudioUi::draw redraws on change).
  struct ViewKey {
    uint64_t scene = 0;
    int frame = 0;
    std::array<float, 6> camera{};
    std::array<int, 6> style{};
    int width = 0, height = 0;
    bool operator==(const ViewKey& o) const {
      return scene == o.scene && frame == o.frame && camera == o.camera && style == o.style &&
             width == o.width && height == o.height;
    }
  };
  std::unique_ptr<render::ProgressiveView> view_;
  std::optional<ViewKey> view_key_;     // what view_->shown() shows
  std::optional<ViewKey> pending_key_;  // what view_ is drawing
  uint64_t view_redraws_ = 0;
  bool scene_is_preview_ = false;
  // Timeline drag state.
  enum class Drag { kNone, kScrub, kSelect, kPan } drag_ = Drag::kNone;
  float drag_x0_ = 0;
};

}  // namespace xmogen::ui
