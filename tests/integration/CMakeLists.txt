# SPDX-License-Identifier: Apache-2.0
followd_add_subdirs()
