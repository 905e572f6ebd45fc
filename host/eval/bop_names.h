// Names the BOP toolkit parses. A results file is METHOD_DATASET-SPLIT[-SPLITTYPE].csv and the
// toolkit splits its name at '_' and then '-' (inout.parse_result_filename), then reads the
// dataset from DATASETS_PATH/DATASET/SPLIT[_SPLITTYPE]/. So neither the method nor the dataset
// name may hold '_', '-' or '.', and a split folder `train_pbr` is written `train-pbr`.
#pragma once

#include <string>

namespace pvn3d::bop {

// The dataset folder's name without the characters the toolkit's parser splits on or chokes on:
// only ASCII letters and digits are kept ("my_synth" -> "mysynth", "synth-v2" -> "synthv2");
// "dataset" when none is left. The toolkit then needs the dataset at DATASETS_PATH/<that name>.
std::string toolkit_dataset_name(const std::string& folder_name);

// The split as the file name carries it: SPLIT or SPLIT-TYPE for a folder SPLIT_TYPE
// ("test" -> "test", "train_pbr" -> "train-pbr"). A folder name with more than one '_', or a
// '-' or '.', has no such form: its characters other than letters and digits are dropped after
// the first '_' and `exact` is set false (the toolkit will then not find that folder).
std::string toolkit_split_name(const std::string& split_folder, bool* exact = nullptr);

// pvn3dvk_DATASET-SPLIT.csv for a dataset folder and split.
std::string results_csv_name(const std::string& dataset_folder_name, const std::string& split);

}  // namespace pvn3d::bop
